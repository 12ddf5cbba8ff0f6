// MasterServer: the master daemon's socket loop (docs/farm.md, docs/protocol.md, docs/master.md).
// One ROUTER socket serves workers and clients: every inbound message is decoded and checked by
// the wire codec, turned into calls on the Scheduler (pure logic), and the scheduler's decisions
// and events into messages; scene bundles are stored and served by the BundleStore; each job's
// results are checked and kept by its JobAssembler, which writes complete frames (shader files,
// Proc phase, PSD). A bad message is logged and dropped: the master never dies of input.
//
// Ownership: owns the ZeroMQ context and socket, the scheduler, the stores and the jobs.
// Thread contract: bind() and run() on one thread; `stop` may be set from any thread.
#pragma once

#include <atomic>
#include <chrono>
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
  uint32_t defaultSlabRows = 16;              // when the job's slab_rows is 0
  std::function<void(const std::string&)> log;
};

class MasterServer {
 public:
  static Result<std::unique_ptr<MasterServer>> bind(MasterOptions options);
  ~MasterServer();
  MasterServer(const MasterServer&) = delete;
  MasterServer& operator=(const MasterServer&) = delete;

  std::string endpoint() const;  // the bound endpoint, port resolved (tcp://127.0.0.1:40123)
  // Serves until `stop` is set (checked at least every 100 ms).
  Status run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  explicit MasterServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slabfarm::master
