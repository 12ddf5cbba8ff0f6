// TraceWorkers: per-worker trace scratch and what is gathered after the trace (see
// trace_workers.h).
#include "trace_workers.h"

namespace slabfarm {

TraceWorkers::TraceWorkers(unsigned threads, bool recordRays)
    : scratch_(threads), recorded_(recordRays ? threads : 0) {
  for (unsigned t = 0; t < threads && recordRays; ++t) scratch_[t].record = &recorded_[t];
}

void TraceWorkers::gather(RenderStatistics& stats, std::vector<RecordedRay>* sink, std::mutex& sinkMutex) {
  for (const TraceScratch& s : scratch_)
    for (int k = 0; k < kRenderRayKinds; ++k) stats.rays[size_t(k)] += s.counters.count[size_t(k)];
  if (sink) {
    std::lock_guard<std::mutex> lock(sinkMutex);
    for (auto& r : recorded_) sink->insert(sink->end(), r.begin(), r.end());
  }
}

}  // namespace slabfarm
