// The worker daemon: the socket loop of `slabfarm worker` (docs/worker.md, "The socket loop";
// the wire is docs/protocol.md). One DEALER connected to the master's ROUTER, with the worker
// id as its routing id so the master recognises a reconnect (ROUTER_HANDOVER):
//   hello (capabilities, shaders) + work_request{1} on every (re)connection;
//   an assignment: the scene bundle from the cache, or fetched in 1 MiB chunks with up to four
//     requests outstanding — as its manifest and the blobs the bounded blob cache lacks
//     (docs/bundles.md), or as one archive from an older master; the job's settings and shaders; a refusal (ok = false, refused)
//     when this worker lacks a shader or has another version of it;
//   the slab rendered by SlabRunner on a render thread while this loop keeps reading and
//     sending heartbeats (every `heartbeat`, with the slab in progress); the result (encoded
//     rows + shader files in farm's layout, slab_result_wire.h), then work_request{1} again;
//   cancel: a slab's (its result is not sent) or a whole job's (its renderer is dropped too);
//   a master silent for `deadAfter` (no valid message): the socket is closed and a new one
//     connects after a back-off of backoffMin, doubling to backoffMax, reset by any valid
//     message from the master (the Paranoid Pirate worker, docs/protocol.md "ZeroMQ patterns").
// A malformed or unexpected message is logged (one line) and dropped: nothing the master sends
// ends the loop.
//
// The loop itself is WorkerLoop (worker_loop.h); the options' checks are worker_options.h.
//
// Ownership: runWorkerDaemon owns its ZeroMQ context, socket, bundle cache, slab runner and
// render thread; all are gone when it returns. Thread contract: runWorkerDaemon blocks the
// calling thread until `stop` is set (by any thread, e.g. a signal handler's flag); `log` is
// called from that thread only, one line per event.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "blob_cache.h"
#include "slabfarm/curve_keys.h"
#include "slabfarm/status.h"

namespace slabfarm::worker {

struct WorkerDaemonOptions {
  std::string master = "tcp://127.0.0.1:7450";
  std::string workerId;                     // empty: "<hostname>-<pid>"
  std::filesystem::path cacheDir;           // bundle cache root
  uint64_t cacheBytes = kDefaultBlobCacheBytes;  // the blob cache's bound (blob_cache.h)
  std::filesystem::path stagingDir;         // per-slab staging root
  std::vector<std::string> shaderPath;      // the worker's own --shader-path folders
  uint32_t threads = 0;                     // render threads (0: all cores)
  // The slab process (docs/sandbox.md): slabs render in a child of this daemon, so that a
  // shader that crashes or hangs fails its slab, not the daemon. Off: in this process (tests
  // and measurements only).
  bool sandbox = true;
  uint64_t slabMemoryBytes = 0;                   // its RLIMIT_AS; 0: the host's physical memory
  std::filesystem::path slabProcessExecutable;    // empty: this binary (/proc/self/exe)
  std::chrono::milliseconds heartbeat{1000};
  std::chrono::milliseconds deadAfter{3000};     // master silent this long: reconnect
  std::chrono::milliseconds backoffMin{1000}, backoffMax{32000};
  std::function<void(const std::string&)> log;   // one line per event
  // CURVE (docs/keys.md): this worker's key pair (.key) and the master's public key (.pub),
  // both or neither; runWorkerDaemon reads them into `curve` before it connects.
  std::filesystem::path keyFile, masterKeyFile;
  CurveClientKeys curve;
};

// Connects and serves until `stop` is set; reconnects with back-off (1 s doubling to 32 s)
// when the master is silent for deadAfter. Errors only for bad options (the loop itself never
// ends on input: a bad message is logged and dropped): an empty cache or staging folder, a
// worker id that cannot be a routing id, intervals out of order (heartbeat < deadAfter,
// 0 < backoffMin <= backoffMax), a master endpoint ZeroMQ refuses, a cache folder that cannot
// be made, an unreadable shader on the shader path.
Status runWorkerDaemon(const WorkerDaemonOptions& options, const std::atomic<bool>& stop);

}  // namespace slabfarm::worker
