// The slab process's memory limit (its RLIMIT_AS, docs/sandbox.md "Limits"): the worker's
// --slab-memory, or by default the host's physical memory — a shader that allocates without
// bound fails its slab instead of driving the host into the OOM killer; a render the host could
// not hold anyway loses nothing.
// Pure function of the options (it reads the host's memory); thread-safe.
#pragma once

#include <cstdint>

#include "slabfarm/status.h"
#include "worker_daemon.h"

namespace slabfarm::worker {

inline constexpr uint64_t kMinSlabMemoryBytes = uint64_t{1024} << 20;

// Fills o.slabMemoryBytes when 0 (the host's memory; stays 0, no limit, when the host does not
// say). Errors: a limit under kMinSlabMemoryBytes ("worker: slab memory 16 MiB: must be at
// least 1024 MiB": the binary's libraries, thread stacks and malloc arenas reserve several
// hundred MiB of address space before a scene is loaded).
Status resolveSlabMemory(WorkerDaemonOptions& o);

}  // namespace slabfarm::worker
