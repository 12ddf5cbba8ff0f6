// WorkerLoop: the worker daemon's socket loop behind runWorkerDaemon (worker_daemon.h has the
// protocol it speaks). Its parts, by file: the loop and the connection's life — connect, poll,
// the master's silence, back-off (worker_loop.cpp); what it sends — hello, work requests,
// heartbeats, results (worker_messages.cpp); the slab it holds — assignment, bundle fetch,
// cancel, render on the task thread and its outcome (worker_slab.cpp).
//
// Ownership: owns the options, the bundle and blob caches, the slab runner, the ZeroMQ context and
// socket, the held slab and the task thread; borrows `stop`. Thread contract: every method on
// the thread that calls run(); the task thread sees only what startRender hands it.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include <zmq.hpp>

#include "blob_cache.h"
#include "bundle_cache.h"
#include "held_slab.h"
#include "slab_runner.h"
#include "slab_sandbox.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/status.h"
#include "task_thread.h"
#include "worker_daemon.h"

namespace slabfarm::worker {

class WorkerLoop {
 public:
  using Clock = std::chrono::steady_clock;

  // REQUIRES: options resolved (resolveWorkerOptions).
  WorkerLoop(WorkerDaemonOptions options, std::unique_ptr<BundleCache> cache, std::unique_ptr<BlobCache> blobs,
             std::unique_ptr<SlabRunner> runner, std::unique_ptr<SlabSandbox> sandbox, const std::atomic<bool>& stop);

  // Serves until `stop`; an error only when the first connection cannot be made.
  Status run();

 private:
  void log(const std::string& line) const {
    if (o_.log) o_.log(line);
  }

  // The connection (worker_loop.cpp).
  Status connect(Clock::time_point now);
  void disconnect(Clock::time_point now, const std::string& why);
  void poll(std::chrono::milliseconds timeout);
  void tend(Clock::time_point now);
  void handle(proto::WireMessage&& m, Clock::time_point now);

  // What it sends (worker_messages.cpp).
  bool sendMessage(proto::WireMessage&& m, const std::string& what);
  void sendHello();
  void sendWorkRequest();
  void sendHeartbeat();
  void sendResult(proto::WireMessage&& m);
  void failSlab(const std::string& error, bool refused);

  // The held slab (worker_slab.cpp).
  void onAssignment(const v1::SlabAssignment& a, Clock::time_point now);
  void onChunk(proto::WireMessage&& m, Clock::time_point now);
  void onBlobChunk(proto::WireMessage&& m, Clock::time_point now);
  void onCancel(const v1::Cancel& c);
  void onError(const v1::Envelope& e);
  void startFetch(Clock::time_point now);  // the archive, or the manifest's missing blobs
  void pumpFetch(Clock::time_point now);
  void pumpSceneFetch(Clock::time_point now);
  void finishSceneFetch(Clock::time_point now);
  void pumpTasks();
  void finishTask(TaskOutcome out);
  void startRender();

  WorkerDaemonOptions o_;
  std::unique_ptr<BundleCache> cache_;  // archives (older masters)
  std::unique_ptr<BlobCache> blobs_;    // manifests and their files, bounded (blob_cache.h)
  std::unique_ptr<SlabRunner> runner_;    // shaders() for the hello; renders when no sandbox
  std::unique_ptr<SlabSandbox> sandbox_;  // the slab process (docs/sandbox.md); null: in process
  const std::atomic<bool>& stop_;
  std::string isa_;  // Embree's kernels on this CPU, found at the first hello

  zmq::context_t context_{1};
  std::optional<zmq::socket_t> socket_;
  Clock::time_point lastHeard_, lastHeartbeat_, nextConnect_;
  std::chrono::milliseconds backoff_;
  uint64_t nextRequestId_ = 0;

  std::optional<HeldSlab> slab_;
  std::optional<proto::WireMessage> heldResult_;  // finished while disconnected
  std::set<std::string> jobsToFinish_;             // cancelled whole: their renderers go
  TaskThread task_;
};

}  // namespace slabfarm::worker
