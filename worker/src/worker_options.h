// The worker daemon's options checked and completed before anything starts: the one place its
// "bad options" errors come from (docs/worker.md, "The socket loop").
// Pure function (it reads the host name and the core count); thread-safe.
#pragma once

#include "slabfarm/status.h"
#include "worker_daemon.h"

namespace slabfarm::worker {

// OK and `o` completed (worker id "<hostname>-<pid>" when empty, threads = the cores when 0),
// or the first problem, one line: no endpoint, cache or staging folder; a worker id a routing
// id cannot be (over 255 bytes, control bytes); threads over kMaxRenderThreads; intervals out
// of order ("worker: dead after 3000 ms: must be longer than the heartbeat 3000 ms").
Status resolveWorkerOptions(WorkerDaemonOptions& o);

}  // namespace slabfarm::worker
