// metricsPage (metrics_page.h).
#include "metrics_page.h"

#include "prometheus_text.h"
#include "slabfarm/status_json.h"

namespace slabfarm::master {

std::string metricsPage(const MasterSnapshot& s) {
  PrometheusText out;
  double alive = 0;
  for (const v1::WorkerStatus& w : s.workers) alive += w.alive() ? 1 : 0;
  out.gauge("slabfarm_workers_alive", "Workers alive (heard within the dead-after time).", alive);
  out.gauge("slabfarm_workers", "Workers the master has seen since it started, alive or not.", double(s.workers.size()));
  std::vector<MetricSample> jobs;
  for (const char* state : {"queued", "running", "done", "failed", "cancelled"}) {
    double n = 0;
    for (const auto& job : s.jobs) n += std::string(jobStateText(job->state())) == state ? 1 : 0;
    jobs.push_back({{{"state", state}}, n});
  }
  out.gauge("slabfarm_jobs", "Jobs the master knows, by state (ended jobs of earlier runs included).", jobs);
  out.gauge("slabfarm_queue_depth", "Slabs waiting for a worker, over every job.", double(s.queueDepth));
  out.counter("slabfarm_slabs_completed_total", "Slab results accepted (the first valid result of each slab).",
              double(s.metrics.slabsCompleted));
  out.counter("slabfarm_slab_requeues_total",
              "Slabs put back in the queue: a failure, a refusal or a worker's death.", double(s.metrics.slabRequeues));
  out.counter("slabfarm_bytes_received_total", "Bytes of every message the master read (routing ids included).",
              double(s.wire.received));
  out.counter("slabfarm_bytes_sent_total", "Bytes of every message the master sent (routing ids included).",
              double(s.wire.sent));
  out.histogram("slabfarm_slab_render_seconds", "A slab's render time on its worker (trace, resolve, encode).",
                s.metrics.slabRenderSeconds);
  out.histogram("slabfarm_frame_assembly_seconds",
                "A frame's write on the master (shader files, Proc phase, stitching, PSD or EXR).",
                s.metrics.frameAssemblySeconds);
  out.gauge("slabfarm_uptime_seconds", "Seconds since the master started.", s.uptimeSeconds);
  return out.text();
}

}  // namespace slabfarm::master
