// TraceWorkers: the per-worker state of one slab's trace — each worker's TraceScratch (ray
// scratch and ray counters) and, when rays are recorded, its own list of recorded rays — and
// what is gathered from them once the trace is over.
// Ownership: owns the scratch and the lists (each scratch points at its list, so the object
// does not move). Thread contract: during the trace, worker w touches only scratch(w); gather()
// after the trace, on the calling thread.
#pragma once

#include <mutex>
#include <vector>

#include "slabfarm/frame_renderer.h"
#include "slabfarm/slab_result.h"
#include "subpixel_tracer.h"

namespace slabfarm {

class TraceWorkers {
 public:
  TraceWorkers(unsigned threads, bool recordRays);
  TraceWorkers(const TraceWorkers&) = delete;
  TraceWorkers& operator=(const TraceWorkers&) = delete;

  TraceScratch& scratch(unsigned worker) { return scratch_[worker]; }

  // Adds every worker's ray counts to stats and appends the recorded rays to `sink` (when set,
  // under sinkMutex), worker after worker.
  void gather(RenderStatistics& stats, std::vector<RecordedRay>* sink, std::mutex& sinkMutex);

 private:
  std::vector<TraceScratch> scratch_;
  std::vector<std::vector<RecordedRay>> recorded_;
};

}  // namespace slabfarm
