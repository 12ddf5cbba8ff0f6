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
// called from the loop's, the writer's and the off-loop lane's threads, never from two at once;
// the before* hooks on the thread each names. With options.http, the HTTP side answers on
// threads of its own from snapshots the loop publishes (docs/api.md), from bind() until the
// MasterServer is destroyed.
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

#include "master_limits.h"
#include "slabfarm/status.h"

namespace slabfarm::master {

struct MasterOptions {
  std::string bind = "tcp://127.0.0.1:7450";  // tcp://HOST:0 picks a free port
  std::filesystem::path spool;                // bundles and per-job scratch (created)
  // The folders jobs' outputs must resolve under (created; a relative output goes under the
  // first). Empty: <spool>/outputs alone (docs/output-roots.md).
  std::vector<std::filesystem::path> outputRoots;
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
  // A cost cut's share of the frame left for batches of smaller slabs at its end, which the
  // pull balances (SlabPlanLimits::tailShare; 0: one equal-cost slab per slot).
  double slabTailShare = 0.1;
  // The share of the probe's cost a cost cut spreads evenly over the rows first
  // (SlabPlanLimits::flatShare): the probe undervalues cheap rows.
  double slabFlatCostShare = 0.3;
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
  // Tests only: called on the off-loop lane (off_loop_lane.h, a pool helper) before a submit's
  // check (prepareJob), before the chunk that completes an upload (a blob or an archive: its
  // hash is checked then), and before an archive is packed from blobs for an older worker.
  std::function<void()> beforeSubmitCheck;
  std::function<void()> beforeBlobVerify;
  std::function<void()> beforeArchivePack;
  std::function<void(const std::string&)> log;
  // What jobs and messages may make the master allocate (docs/limits.md).
  MasterLimits limits = defaultMasterLimits(machineMemoryBytes());
  // CURVE and roles (docs/keys.md). keyFile: the master's secret (a keygen .key); with it,
  // authorizedFile (`ROLE Z85KEY NAME` lines) is required and only its keys get a session.
  // Without keys every peer is an admin, and only a local bind is allowed unless `insecure`.
  std::filesystem::path keyFile;
  std::filesystem::path authorizedFile;
  bool insecure = false;
  // Set (e.g. by a SIGHUP handler) to re-read authorizedFile; the ZAP thread clears it.
  std::atomic<bool>* reloadKeys = nullptr;
  // The HTTP side (docs/api.md): "HOST:PORT" to serve /metrics and /api/v1/* on (port 0 picks
  // one; empty: none). Off loopback it needs httpToken (a file holding the bearer token) unless
  // `insecure`. The loop publishes what it serves at most every snapshotEvery.
  std::string http;
  std::filesystem::path httpToken;
  std::chrono::milliseconds snapshotEvery{200};
};

class MasterServer {
 public:
  static Result<std::unique_ptr<MasterServer>> bind(MasterOptions options);
  ~MasterServer();
  MasterServer(const MasterServer&) = delete;
  MasterServer& operator=(const MasterServer&) = delete;

  std::string endpoint() const;  // the bound endpoint, port resolved (tcp://127.0.0.1:40123)
  std::string httpUrl() const;   // "http://127.0.0.1:8080", the port resolved; "" without --http
  // Serves until `stop` is set (checked at least every 100 ms), then waits for the frame
  // being written; frames queued behind it are not written (logged).
  Status run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  explicit MasterServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slabfarm::master
