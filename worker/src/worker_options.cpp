// resolveWorkerOptions (worker_options.h).
#include "worker_options.h"

#include <unistd.h>

#include <algorithm>
#include <thread>

#include "duration_text.h"
#include "slab_memory_limit.h"
#include "slabfarm/relative_name.h"
#include "slabfarm/render_settings.h"
#include "this_host.h"

namespace slabfarm::worker {

Status resolveWorkerOptions(WorkerDaemonOptions& o) {
  if (o.master.empty()) return Status::invalidArgument("worker: no master endpoint");
  if (o.cacheDir.empty()) return Status::invalidArgument("worker: no bundle cache folder");
  if (o.stagingDir.empty()) return Status::invalidArgument("worker: no staging folder");
  if (o.workerId.empty()) o.workerId = thisHostName() + "-" + std::to_string(::getpid());
  // A ZeroMQ routing id is 1..255 bytes and may not start with a zero byte; it is also shown
  // in the master's logs and `slabfarm workers`, so control bytes are refused.
  if (o.workerId.size() > 255)
    return Status::invalidArgument("worker id " + quotedName(o.workerId) + ": longer than 255 bytes");
  for (unsigned char c : o.workerId)
    if (c < 0x20 || c == 0x7f)
      return Status::invalidArgument("worker id " + quotedName(o.workerId) + ": control characters");
  if (o.threads > kMaxRenderThreads)
    return Status::invalidArgument("worker: threads " + std::to_string(o.threads) + ": must be 0.." +
                                   std::to_string(kMaxRenderThreads));
  if (o.threads == 0) o.threads = std::max(1u, std::thread::hardware_concurrency());
  if (Status s = resolveSlabMemory(o); !s.isOk()) return s;
  if (o.heartbeat.count() <= 0) return Status::invalidArgument("worker: heartbeat " + msText(o.heartbeat) + ": must be > 0");
  if (o.deadAfter <= o.heartbeat)
    return Status::invalidArgument("worker: dead after " + msText(o.deadAfter) + ": must be longer than the heartbeat " +
                                   msText(o.heartbeat));
  if (o.backoffMin.count() <= 0 || o.backoffMax < o.backoffMin)
    return Status::invalidArgument("worker: back-off " + msText(o.backoffMin) + " to " + msText(o.backoffMax) +
                                   ": must satisfy 0 < min <= max");
  return Status::ok();
}

}  // namespace slabfarm::worker
