// The API's JSON documents (api_documents.h).
#include "api_documents.h"

#include "slabfarm/status_json.h"

namespace slabfarm::master {

using nlohmann::ordered_json;

ordered_json statusDocument(const MasterSnapshot& s) {
  ordered_json byState{{"queued", 0}, {"running", 0}, {"done", 0}, {"failed", 0}, {"cancelled", 0}};
  for (const auto& job : s.jobs) {
    const char* state = jobStateText(job->state());
    if (byState.contains(state)) byState[state] = byState[state].get<uint64_t>() + 1;
  }
  uint64_t alive = 0;
  for (const v1::WorkerStatus& w : s.workers) alive += w.alive() ? 1 : 0;
  return ordered_json{{"version", s.version},
                      {"commit", s.gitCommit},
                      {"uptime_seconds", s.uptimeSeconds},
                      {"endpoint", s.endpoint},
                      {"keyed", s.keyed},
                      {"master_run", s.masterRun},
                      {"jobs_total", s.jobs.size()},
                      {"jobs_by_state", std::move(byState)},
                      {"workers_total", s.workers.size()},
                      {"workers_alive", alive},
                      {"queue_depth", s.queueDepth},
                      {"slabs_completed", s.metrics.slabsCompleted}};
}

ordered_json jobsDocument(const MasterSnapshot& s) {
  ordered_json jobs = ordered_json::array();
  for (const auto& job : s.jobs) jobs.push_back(jobJson(*job));
  return ordered_json{{"jobs", std::move(jobs)}};
}

std::optional<ordered_json> jobDocument(const MasterSnapshot& s, const std::string& id) {
  for (const auto& job : s.jobs)
    if (job->job_id() == id) return jobDetailJson(*job);
  return std::nullopt;
}

ordered_json workersDocument(const MasterSnapshot& s) {
  ordered_json workers = ordered_json::array();
  for (const v1::WorkerStatus& w : s.workers) workers.push_back(workerJson(w));
  return ordered_json{{"workers", std::move(workers)}};
}

}  // namespace slabfarm::master
