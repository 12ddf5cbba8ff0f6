// MasterMetrics: the counters and histograms the master keeps for /metrics (docs/api.md,
// "Metrics"), counted where the events happen on the loop: a slab's result booked (with the
// worker's render time), a frame written (its assembly time), a slab re-queued. Bytes in and
// out are WireCounters' (wire_traffic.h); gauges (workers alive, jobs by state, queue depth) are
// read from the scheduler when a snapshot is taken (master_snapshot.h).
// Thread contract: a plain value owned by the loop; the HTTP side reads the snapshot's copy.
#pragma once

#include <cstdint>

#include "histogram.h"

namespace slabfarm::master {

struct MasterMetrics {
  uint64_t slabsCompleted = 0;  // results accepted (first valid result of a slab)
  uint64_t slabRequeues = 0;    // slabs put back in the queue: a failure, a refusal, a worker's death
  // A slab's render on its worker (trace + resolve + encode): from interactive previews (10 ms)
  // to big frames' slabs (minutes).
  Histogram slabRenderSeconds{{0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 25, 60, 150, 300, 600}};
  // A frame's write on the master (shader files, Proc, stitching, PSD/EXR).
  Histogram frameAssemblySeconds{{0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120}};
};

}  // namespace slabfarm::master
