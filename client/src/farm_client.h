// FarmClient: a connection to a slabfarm master for clients (`slabfarm submit`, `status`,
// `cancel`, `workers`, `render -j N`; docs/farm.md, docs/protocol.md "Client <-> master").
// One ZeroMQ DEALER connected to the master's ROUTER; each call sends one request (its own
// request_id) and waits for the reply that echoes it, ignoring anything else that arrives
// (a late reply to an earlier call that timed out, progress events of an earlier watch).
//
// submit makes the scene's manifest (makeSceneManifest: each file's name, size and SHA-256;
// docs/bundles.md), offers it to the master (bundle_offer), uploads only the blobs the master
// answers it lacks (blobs_wanted) as blob_chunk messages of 1 MiB in offset order, then sends
// the JobSubmit (the job's settings as job_settings_wire.h writes them, bundle reference with
// the manifest's hash, output pattern, priority). An unchanged scene submitted again uploads no
// scene bytes. The master must be one that knows bundle_offer (docs/bundles.md, "Older peers"). wait watches a job until it is
// done, failed or cancelled: it sends `watch` for the master's progress events and asks
// `status` every statusEvery (and at once after each event), so it ends even if an event is
// lost and notices a master that stops answering.
//
// Following across a master's restart (docs/client-reconnect.md): the socket redials a master
// that went away (0.1 s, doubling to 2 s); status, workers and wait's status requests are sent
// again on the same backoff while unanswered (resend_schedule.h), an answer to any copy counts;
// wait watches again when a status comes from another master run (JobStatus.master_run) and
// gives up only after `silence` without any answer. submit and cancel are sent once (sent
// again, a submit could make two jobs).
//
// Errors are one line naming the master: "master tcp://127.0.0.1:7450: no answer in 10 s",
// "master tcp://...: job j9: unknown job" (the master's own text after the endpoint).
// Ownership: owns its ZeroMQ context and socket. Thread contract: one thread at a time (a
// ZeroMQ socket is not thread-safe); the callbacks run on the calling thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "client_key_files.h"
#include "farm_status.h"
#include "slabfarm/render_job.h"
#include "slabfarm/status.h"

namespace slabfarm::client {

inline constexpr const char* kDefaultMasterEndpoint = "tcp://127.0.0.1:7450";
inline constexpr std::chrono::milliseconds kDefaultTimeout{10000};
inline constexpr size_t kBundleChunkBytes = size_t{1} << 20;

struct WaitOptions {
  std::chrono::milliseconds statusEvery{500};  // how often wait asks for the job's status
  // A status request unanswered this long fails the wait ("no answer in 120 s"); 0: the
  // client's timeout. The master answers nothing while it writes a frame (Proc phase, PSD), so
  // a waiter tolerates more than a one-off request does.
  std::chrono::milliseconds silence{0};
};

struct Submitted {
  std::string jobId;
  std::string bundleSha256Hex;  // of the archive the scene's files pack into (older workers')
  uint64_t bundleBytes = 0;     // that archive's size
  std::string manifestSha256Hex;
  uint32_t files = 0;           // the manifest's entries
  uint32_t blobsUploaded = 0;   // the blobs the master lacked, sent
  uint64_t bytesUploaded = 0;   // their bytes: the scene bytes this submit sent
  std::vector<std::string> warnings;  // the bundle's (referenced files that do not exist)
};

class FarmClient {
 public:
  // Creates the socket and connects it (ZeroMQ connects in the background: a master that is
  // not there shows up as "no answer" on the first call). With `keys`, over CURVE (a master
  // that refuses the key answers nothing: "no answer ...: the master may have refused this
  // key"). Errors: a malformed endpoint, unreadable or malformed key files.
  static Result<FarmClient> connect(const std::string& endpoint,
                                    std::chrono::milliseconds timeout = kDefaultTimeout,
                                    const ClientKeyFiles& keys = {});
  FarmClient(FarmClient&&) noexcept;
  FarmClient& operator=(FarmClient&&) noexcept;
  ~FarmClient();

  const std::string& endpoint() const;

  // Packs the scene at `scenePath`, uploads it, submits the job with `settings` (job.settings;
  // job.scene and job.output are not used: scenePath and outputPattern say where). The output
  // pattern is a path on the master's disk: absolute under one of its output roots, or relative
  // to its first root (docs/output-roots.md); the master refuses others naming the component.
  Result<Submitted> submit(const RenderJob& job, const std::filesystem::path& scenePath,
                           const std::string& outputPattern, int32_t priority = 0);
  // One job (its id) or every job the master knows (empty id).
  Result<std::vector<FarmJobStatus>> status(const std::string& jobId = {});
  Result<FarmJobStatus> cancel(const std::string& jobId);
  Result<std::vector<FarmWorkerStatus>> workers();
  // Until the job is final; onProgress gets every status that differs from the last one and
  // every progress event. `interrupted` is polled about every 100 ms: when it returns true,
  // wait ends with kCancelled ("interrupted") and the job is left as it is.
  Result<FarmJobStatus> wait(const std::string& jobId,
                             const std::function<void(const FarmProgress&)>& onProgress = {},
                             const std::function<bool()>& interrupted = {},
                             const WaitOptions& options = {});

 private:
  struct Impl;
  explicit FarmClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slabfarm::client
