// resolveSlabMemory (slab_memory_limit.h).
#include "slab_memory_limit.h"

#include <string>

#include "this_host.h"

namespace slabfarm::worker {

Status resolveSlabMemory(WorkerDaemonOptions& o) {
  if (o.slabMemoryBytes == 0) {
    o.slabMemoryBytes = thisHostMemory();
    return Status::ok();
  }
  if (o.slabMemoryBytes < kMinSlabMemoryBytes)
    return Status::invalidArgument("worker: slab memory " + std::to_string(o.slabMemoryBytes >> 20) +
                                   " MiB: must be at least " + std::to_string(kMinSlabMemoryBytes >> 20) + " MiB");
  return Status::ok();
}

}  // namespace slabfarm::worker
