// MasterServer: the master daemon's socket loop (docs/farm.md, docs/protocol.md, docs/master.md).
// One ROUTER socket serves workers and clients: every inbound message is decoded and checked by
// the wire codec, turned into calls on the Scheduler (pure logic), and the scheduler's decisions
// and events into messages; scene bundles are stored and served by the BundleStore; each job's
// results are checked and kept by its JobAssembler, which writes complete frames (shader files,
// Proc phase, PSD) on a writer thread of its own, so the loop never goes deaf while a big frame
// is written. A bad message is logged and dropped: the master never dies of input.
//
// Ownership: owns the ZeroMQ context and socket, the scheduler, the stores and the jobs.
// Thread contract: bind() and run() on one thread, run() once; `stop` may be set from any
// thread. run() returns once the frame write in flight (if any) finished; options.log is
// called from the loop's and the writer's threads, never from both at once.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "slabfarm/status.h"

namespace slabfarm::master {

struct MasterOptions {
  std::string bind = "tcp://127.0.0.1:7450";  // tcp://HOST:0 picks a free port
  std::filesystem::path spool;                // bundles and per-job scratch (created)
  std::vector<std::string> shaderPath;        // the master's own shaders (it runs Proc)
  std::chrono::milliseconds heartbeat{1000};
  std::chrono::milliseconds deadAfter{3000};
  // When the job's slab_rows is 0: slabs of this height, or when 0 cut by measured cost
  // (docs/slab-planning.md): a low-resolution probe of the first frame on the thread pool,
  // about equal-cost slabs, as many as the farm alive at submit time takes at once.
  uint32_t defaultSlabRows = 0;
  uint32_t probeScale = 8;                      // the probe renders 1/8 of the width and height
  // The probe's time at most, set-up included: the client waits for the job's id meanwhile
  // (`submit` allows 10 s); a probe over it leaves the job in equal slabs.
  double probeSeconds = 5;
  uint32_t minSlabRows = 8;                     // a cost cut's thinnest slab (the frame allowing)
  uint64_t maxSlabBytes = uint64_t(512) << 20;  // a cost cut's slab holds at most this in
                                                // stored sub-pixels on its worker
  // A cost cut's slab result (its encoded rows, raw at most) is at most this: what the master
  // holds per result in flight (ZeroMQ's receive, the intake) does not grow with the frame's
  // size or its layers.
  uint64_t maxResultBytes = uint64_t(96) << 20;
  // Results held at the intake (decode + spool file) at most; while full the loop stops
  // reading its socket (result_intake.h).
  std::size_t resultIntakeCapacity = 64;
  // Tests only: called on the frame writer thread before each frame's write (a test holds it
  // there to check the loop keeps serving while a frame is written).
  std::function<void(const std::string& job, int32_t frame)> beforeFrameWrite;
  // Tests only: called on the result intake thread before each result's decode and spool
  // write (a test holds it there to check the loop keeps serving meanwhile).
  std::function<void(const std::string& job, int32_t frame)> beforeResultIntake;
  // Tests only: called on the journal's writer thread before each change is written.
  std::function<void()> beforeJournalWrite;
  std::function<void(const std::string&)> log;
  // CURVE and roles (docs/keys.md). keyFile: the master's secret (a keygen .key); with it,
  // authorizedFile (`ROLE Z85KEY NAME` lines) is required and only its keys get a session.
  // Without keys every peer is an admin, and only a local bind is allowed unless `insecure`.
  std::filesystem::path keyFile;
  std::filesystem::path authorizedFile;
  bool insecure = false;
  // Set (e.g. by a SIGHUP handler) to re-read authorizedFile; the ZAP thread clears it.
  std::atomic<bool>* reloadKeys = nullptr;
};

class MasterServer {
 public:
  static Result<std::unique_ptr<MasterServer>> bind(MasterOptions options);
  ~MasterServer();
  MasterServer(const MasterServer&) = delete;
  MasterServer& operator=(const MasterServer&) = delete;

  std::string endpoint() const;  // the bound endpoint, port resolved (tcp://127.0.0.1:40123)
  // Serves until `stop` is set (checked at least every 100 ms), then waits for the frame
  // being written; frames queued behind it are not written (logged).
  Status run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  explicit MasterServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slabfarm::master
