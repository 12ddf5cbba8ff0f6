// MasterLimits: the master's limits on what jobs and messages may make it allocate
// (docs/limits.md): the jobs' sizes (JobLimits: frame bytes, a row of sub-pixels, frames), one
// message (ZMQ_MAXMSGSIZE and the codec's bounds on its socket) and one scene (an archive, or a
// manifest's files together). Defaults derive from the machine's memory; the master's
// --max-frame-bytes, --max-message-bytes and --max-bundle-bytes set them.
// Plain values, fixed at bind(); the functions are pure.
#pragma once

#include <cstdint>

#include "slabfarm/job_limits.h"
#include "slabfarm/machine_memory.h"

namespace slabfarm::master {

struct MasterLimits {
  JobLimits job;
  uint64_t maxMessageBytes = 0;  // all frames of one message; one frame at most 512 MiB of it
  uint64_t maxBundleBytes = 0;   // a scene: the archive, or the files its manifest lists
};

// On a machine of `memoryBytes`: the job limits' defaults (defaultJobLimits), messages of a
// sixteenth of the memory within [128 MiB, 1 GiB], scenes of a quarter within [256 MiB, 4 GiB].
MasterLimits defaultMasterLimits(uint64_t memoryBytes);

}  // namespace slabfarm::master
