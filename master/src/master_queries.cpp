// MasterServer::Impl: what clients ask (master_loop.h): a job's status, or every job's, and the
// workers with their latest hellos (docs/master.md, "Queries"; docs/farm.md, status/workers).
// Jobs that ended before a restart are answered from what the journal kept (endedBefore).
#include <algorithm>
#include <cstdlib>
#include <random>

#include "master_loop.h"

namespace slabfarm::master {
namespace {

v1::JobStatus::State stateOf(JobPhase p) {
  switch (p) {
    case JobPhase::kQueued: return v1::JobStatus::QUEUED;
    case JobPhase::kRunning: return v1::JobStatus::RUNNING;
    case JobPhase::kDone: return v1::JobStatus::DONE;
    case JobPhase::kFailed: return v1::JobStatus::FAILED;
    case JobPhase::kCancelled: return v1::JobStatus::CANCELLED;
  }
  return v1::JobStatus::STATE_UNSPECIFIED;
}

}  // namespace

uint64_t MasterServer::Impl::jobNumber(const std::string& id) {
  return id.size() > 1 ? std::strtoull(id.c_str() + 1, nullptr, 10) : 0;
}

uint64_t MasterServer::Impl::drawRunId() {
  std::random_device rd;
  uint64_t id = 0;
  while (id == 0) id = (uint64_t(rd()) << 32) ^ rd();
  return id;
}

v1::JobStatus MasterServer::Impl::statusMessage(const JobStatus& s) const {
  v1::JobStatus out;
  out.set_job_id(s.id);
  out.set_state(stateOf(s.phase));
  out.set_frames_done(s.framesDone);
  out.set_frames_total(s.framesTotal);
  out.set_slabs_done(s.slabsDone);
  out.set_slabs_total(s.slabsTotal);
  out.set_error(!s.error.empty() ? s.error : s.waiting);
  if (auto it = jobs.find(s.id); it != jobs.end()) {
    for (const std::string& o : it->second.outputs) out.add_outputs(o);
    out.set_owner(it->second.owner);
  }
  out.set_master_run(runId);
  return out;
}

std::vector<v1::JobStatus> MasterServer::Impl::allJobStatuses() const {
  std::vector<v1::JobStatus> all;
  for (const auto& [id, kept] : endedBefore) {
    all.push_back(kept);
    all.back().set_master_run(runId);
  }
  for (const JobStatus& s : scheduler.jobs()) all.push_back(statusMessage(s));
  std::stable_sort(all.begin(), all.end(), [](const v1::JobStatus& a, const v1::JobStatus& b) {
    return jobNumber(a.job_id()) < jobNumber(b.job_id());
  });
  return all;
}

void MasterServer::Impl::replyStatus(const std::string& route, const std::string& job, uint64_t request) {
  proto::WireMessage m;
  m.envelope.set_request_id(request);
  v1::JobStatusList* list = m.envelope.mutable_status();
  if (!job.empty() && refuseUnlessMine(route, job, request)) return;
  if (job.empty()) {
    for (v1::JobStatus& s : allJobStatuses())
      if (mayTouch(s.owner())) *list->add_jobs() = std::move(s);  // a client sees its own jobs
  } else if (std::optional<JobStatus> s = scheduler.jobStatus(job)) {
    *list->add_jobs() = statusMessage(*s);
  } else if (auto kept = endedBefore.find(job); kept != endedBefore.end()) {
    *list->add_jobs() = kept->second;
    list->mutable_jobs(0)->set_master_run(runId);
  } else {
    sendError(route, v1::ErrorReply::UNKNOWN_JOB, "job " + job + ": unknown", request);
    return;
  }
  send(route, std::move(m));
}

v1::WorkerList MasterServer::Impl::workerList() const {
  v1::WorkerList list;
  for (const WorkerStatus& w : scheduler.workers()) {
    v1::WorkerStatus* out = list.add_workers();
    if (auto h = helloOf.find(w.id); h != helloOf.end()) *out->mutable_hello() = h->second;
    out->mutable_hello()->set_worker_id(w.id);
    out->mutable_hello()->set_threads(w.threads);
    out->set_alive(w.alive);
    out->set_slabs_in_flight(w.slabsInFlight);
    out->set_milliseconds_since_heartbeat(uint64_t(std::max<int64_t>(w.millisecondsSinceHeard, 0)));
    for (const SlabKey& k : w.inFlight)
      out->add_slabs(k.job + "/" + std::to_string(k.frame) + "/" + std::to_string(k.slab));
  }
  return list;
}

void MasterServer::Impl::replyWorkers(const std::string& route, uint64_t request) {
  proto::WireMessage m;
  m.envelope.set_request_id(request);
  *m.envelope.mutable_workers() = workerList();
  send(route, std::move(m));
}

}  // namespace slabfarm::master
