#include "scheduler.h"

#include <algorithm>
#include <map>
#include <set>
#include <utility>

#include "slabfarm/text.h"

namespace slabfarm::master {

namespace {

// Worker texts end up in one-line status fields and log lines (firstLine); one that says
// nothing is shown as this.
constexpr std::string_view kNoErrorText = "(no error text)";

std::string countWorkers(size_t n) { return std::to_string(n) + (n == 1 ? " worker" : " workers"); }

Status noSuchJob(const std::string& id) { return Status::invalidArgument("job " + id + ": no such job"); }

}  // namespace

const char* reportOutcomeName(ReportOutcome o) {
  switch (o) {
    case ReportOutcome::kAccepted: return "accepted";
    case ReportOutcome::kDuplicate: return "duplicate";
    case ReportOutcome::kUnknown: return "unknown";
  }
  return "?";
}

Scheduler::Scheduler(const Clock& clock, SchedulerConfig config) : clock_(clock), config_(config) {}
Scheduler::~Scheduler() = default;

// ---- jobs

Result<std::string> Scheduler::submit(const JobSpec& spec) {
  if (Status s = validateJobSpec(spec); !s.isOk()) return s;
  std::string id = "j";  // appended, not "j" + ...: GCC 12 -Wrestrict false positive (bug 105329)
  id += std::to_string(nextJob_);
  auto job = std::make_unique<JobState>(JobState::fromSpec(id, nextJob_, spec));
  ++nextJob_;
  JobState* p = job.get();
  jobs_.push_back(std::move(job));
  byId_[id] = p;
  // After every job of the same or a higher priority: FIFO within a priority.
  auto pos = std::find_if(active_.begin(), active_.end(), [&](const JobState* j) { return j->priority < p->priority; });
  active_.insert(pos, p);
  return id;
}

Status Scheduler::resumeJob(const std::string& id, const JobSpec& spec, const std::vector<SlabKey>& done,
                            const std::vector<int32_t>& written) {
  if (Status s = validateJobSpec(spec); !s.isOk()) return s.withContext("job " + id);
  uint64_t number = 0;
  const bool numeric = id.size() > 1 && id[0] == 'j' && id.find_first_not_of("0123456789", 1) == std::string::npos &&
                       id.size() < 19;
  if (numeric) number = std::stoull(id.substr(1));
  if (!numeric || number == 0) return Status::invalidArgument("job " + id + ": not a job id");
  if (byId_.count(id)) return Status::invalidArgument("job " + id + ": already known");
  auto job = std::make_unique<JobState>(JobState::fromSpec(id, number, spec));
  for (const SlabKey& key : done) {
    SlabState* slab = key.job == id ? job->slab(key) : nullptr;
    if (!slab) return Status::invalidArgument(describe(key) + ": not a slab of the job");
    if (slab->done) continue;
    slab->done = true;
    FrameState& frame = *job->frame(key.frame);
    frame.unqueue(key.slab);
    slab->queued = false;
    ++frame.slabsDone;
    ++job->slabsDone;
  }
  for (int32_t f : written) {
    FrameState* frame = job->frame(f);
    if (!frame) return Status::invalidArgument("job " + id + " frame " + std::to_string(f) + ": not a frame of the job");
    if (frame->stage == FrameStage::kWritten) continue;
    for (SlabState& slab : frame->slabs) {
      if (slab.done) continue;
      slab.done = true;
      slab.queued = false;
      ++frame->slabsDone;
      ++job->slabsDone;
    }
    frame->queue.clear();
    frame->stage = FrameStage::kWritten;
    ++job->framesWritten;
  }
  if (job->slabsDone > 0) job->phase = JobPhase::kRunning;
  nextJob_ = std::max(nextJob_, number + 1);
  JobState* p = job.get();
  // In submission order among the jobs already in (resumed jobs come back in their old order).
  auto at = std::find_if(jobs_.begin(), jobs_.end(), [&](const auto& j) { return j->order > p->order; });
  jobs_.insert(at, std::move(job));
  byId_[id] = p;
  auto pos = std::find_if(active_.begin(), active_.end(), [&](const JobState* j) {
    return j->priority < p->priority || (j->priority == p->priority && j->order > p->order);
  });
  active_.insert(pos, p);
  for (FrameState& frame : p->frames) {
    if (frame.stage == FrameStage::kRendering && frame.slabsDone == frame.slabs.size()) {
      frame.stage = FrameStage::kComplete;
      events_.push_back(FrameComplete{id, frame.number});
    }
  }
  if (p->framesWritten == p->framesTotal) endJob(*p, JobPhase::kDone, "");
  return Status::ok();
}

Status Scheduler::cancelJob(const std::string& id) {
  JobState* job = findJob(id);
  if (!job) return noSuchJob(id);
  if (job->finished()) return Status::invalidArgument("job " + id + ": already " + jobPhaseName(job->phase));
  endJob(*job, JobPhase::kCancelled, "");
  return Status::ok();
}

// ---- workers

Status Scheduler::hello(const WorkerInfo& info) {
  if (info.id.empty()) return Status::invalidArgument("worker hello: empty worker id");
  std::vector<InFlightSlab> lost = workers_.hello(info, clock_.now());
  if (!lost.empty()) events_.push_back(WorkerDied{info.id, requeueLost(lost)});
  return Status::ok();
}

bool Scheduler::heartbeat(const std::string& worker) { return workers_.touch(worker, clock_.now()); }

bool Scheduler::requestWork(const std::string& worker, uint32_t credits) {
  return workers_.setCredits(worker, credits, clock_.now());
}

std::vector<Assignment> Scheduler::dispatch() {
  // Round robin over the ready workers, one slab each per pass, earliest asker first: the
  // costliest slabs spread over the farm instead of piling onto the first worker's credits.
  // Passes repeat because an assignment can open a duplicate for a worker that found nothing.
  std::vector<Assignment> out;
  for (bool progress = true; progress;) {
    progress = false;
    for (WorkerRegistry::Worker* w : workers_.ready()) {
      if (std::optional<Assignment> a = pickFor(*w)) {
        out.push_back(std::move(*a));
        progress = true;
      }
    }
  }
  return out;
}

ReportOutcome Scheduler::slabDone(const std::string& worker, const SlabKey& key, uint32_t attempt) {
  JobState* job = nullptr;
  Attempt* a = nullptr;
  if (ReportOutcome o = openReport(worker, key, attempt, job, a); o != ReportOutcome::kAccepted) return o;
  SlabState& slab = *job->slab(key);
  a->state = AttemptState::kWon;
  slab.done = true;
  FrameState& frame = *job->frame(key.frame);
  if (slab.queued) frame.unqueue(key.slab);
  cancelRunning(slab, key, a);
  ++frame.slabsDone;
  ++job->slabsDone;
  if (frame.slabsDone == frame.slabs.size()) {
    frame.stage = FrameStage::kComplete;
    events_.push_back(FrameComplete{job->id, frame.number});
  }
  return ReportOutcome::kAccepted;
}

ReportOutcome Scheduler::slabFailed(const std::string& worker, const SlabKey& key, uint32_t attempt,
                                    std::string_view error) {
  JobState* job = nullptr;
  Attempt* a = nullptr;
  if (ReportOutcome o = openReport(worker, key, attempt, job, a); o != ReportOutcome::kAccepted) return o;
  SlabState& slab = *job->slab(key);
  a->state = AttemptState::kFailed;
  slab.failedOn.insert(worker);
  slab.lastError = firstLine(error, kNoErrorText);
  // With fewer alive workers than maxFailures, waiting for a fresh one could take forever.
  if (slab.failedOn.size() >= config_.maxFailures || !anyoneCanTake(*job, &slab)) {
    endJob(*job, JobPhase::kFailed,
           "frame " + std::to_string(key.frame) + " slab " + std::to_string(key.slab) + " (rows " +
               std::to_string(slab.spec.y0) + "-" + std::to_string(slab.spec.y1) + ") failed on " +
               countWorkers(slab.failedOn.size()) + ": " + slab.lastError);
    return ReportOutcome::kAccepted;
  }
  if (!job->frame(key.frame)->requeueFront({key.slab}).empty())
    events_.push_back(SlabRequeued{key, "failed on " + worker + ": " + slab.lastError});
  return ReportOutcome::kAccepted;
}

ReportOutcome Scheduler::workerRefused(const std::string& worker, const std::string& jobId, std::string_view reason) {
  workers_.touch(worker, clock_.now());
  JobState* job = activeJob(jobId);
  WorkerRegistry::Worker* w = workers_.find(worker);
  if (!job || !w) return ReportOutcome::kUnknown;
  job->refusedBy.insert(worker);
  const std::string why = firstLine(reason, kNoErrorText);
  std::vector<InFlightSlab> mine;
  for (const InFlightSlab& s : w->inFlight)
    if (s.slab.job == jobId) mine.push_back(s);
  for (const InFlightSlab& s : mine) {
    workers_.release(worker, s);
    job->slab(s.slab)->attempt(s.attempt)->state = AttemptState::kRefused;
  }
  if (!anyoneCanTake(*job, nullptr)) {
    endJob(*job, JobPhase::kFailed, "no worker can take the job: " + worker + " refused it: " + why);
    return ReportOutcome::kAccepted;
  }
  for (const SlabKey& k : requeue(*job, mine)) events_.push_back(SlabRequeued{k, "refused by " + worker + ": " + why});
  return ReportOutcome::kAccepted;
}

void Scheduler::tick() {
  for (WorkerRegistry::Death& d : workers_.expire(clock_.now(), config_.deadAfter))
    events_.push_back(WorkerDied{d.worker, requeueLost(d.lost)});
}

std::optional<Scheduler::time_point> Scheduler::nextDeadline() const {
  return workers_.nextExpiry(config_.deadAfter);
}

// ---- frames

Status Scheduler::frameWritten(const std::string& id, int32_t frameNumber) {
  JobState* job = findJob(id);
  if (!job) return noSuchJob(id);
  const std::string where = "job " + id + " frame " + std::to_string(frameNumber);
  if (job->finished()) return Status::invalidArgument(where + ": the job is " + jobPhaseName(job->phase));
  FrameState* frame = job->frame(frameNumber);
  if (!frame) return Status::invalidArgument(where + ": no such frame");
  if (frame->stage == FrameStage::kWritten) return Status::invalidArgument(where + ": already written");
  if (frame->stage != FrameStage::kComplete)
    return Status::invalidArgument(where + ": not complete (" + std::to_string(frame->slabsDone) + " of " +
                                   std::to_string(frame->slabs.size()) + " slabs done)");
  frame->stage = FrameStage::kWritten;
  if (++job->framesWritten == job->framesTotal) endJob(*job, JobPhase::kDone, "");
  return Status::ok();
}

Status Scheduler::frameFailed(const std::string& id, int32_t frameNumber, std::string_view error) {
  JobState* job = findJob(id);
  if (!job) return noSuchJob(id);
  const std::string where = "job " + id + " frame " + std::to_string(frameNumber);
  if (job->finished()) return Status::invalidArgument(where + ": the job is " + jobPhaseName(job->phase));
  FrameState* frame = job->frame(frameNumber);
  if (!frame) return Status::invalidArgument(where + ": no such frame");
  if (frame->stage == FrameStage::kWritten) return Status::invalidArgument(where + ": already written");
  endJob(*job, JobPhase::kFailed, "frame " + std::to_string(frameNumber) + ": " + firstLine(error, kNoErrorText));
  return Status::ok();
}

// ---- queries

std::optional<JobStatus> Scheduler::jobStatus(const std::string& id) const {
  const JobState* job = findJob(id);
  if (!job) return std::nullopt;
  return statusOf(*job);
}

std::vector<JobStatus> Scheduler::jobs() const {
  std::vector<JobStatus> out;
  for (const auto& job : jobs_) out.push_back(statusOf(*job));
  return out;
}

std::vector<WorkerStatus> Scheduler::workers() const { return workers_.status(clock_.now()); }

std::optional<SlabSpec> Scheduler::slab(const SlabKey& key) const {
  const JobState* job = findJob(key.job);
  if (!job || job->finished()) return std::nullopt;
  const SlabState* s = job->slab(key);
  return s ? std::optional<SlabSpec>(s->spec) : std::nullopt;
}

std::vector<Event> Scheduler::takeEvents() { return std::exchange(events_, {}); }

// ---- internals

JobState* Scheduler::findJob(const std::string& id) {
  auto it = byId_.find(id);
  return it == byId_.end() ? nullptr : it->second;
}

const JobState* Scheduler::findJob(const std::string& id) const {
  auto it = byId_.find(id);
  return it == byId_.end() ? nullptr : it->second;
}

JobState* Scheduler::activeJob(const std::string& id) {
  JobState* job = findJob(id);
  return job && !job->finished() ? job : nullptr;
}

bool Scheduler::canTakeJob(const WorkerRegistry::Worker& w, const JobState& job) const {
  return w.alive && !job.refusedBy.contains(w.info.id) && w.hasShaders(job.shaders);
}

bool Scheduler::anyoneCanTake(const JobState& job, const SlabState* slab) const {
  for (const WorkerRegistry::Worker* w : workers_.alive())
    if (canTakeJob(*w, job) && (!slab || !slab->failedOn.contains(w->info.id))) return true;
  return false;
}

std::optional<Assignment> Scheduler::pickFor(WorkerRegistry::Worker& w) {
  for (JobState* job : active_) {
    if (!canTakeJob(w, *job)) continue;
    for (FrameState& frame : job->frames) {
      if (frame.stage != FrameStage::kRendering) continue;
      for (uint32_t index : frame.queue)
        if (!frame.slabs[index].failedOn.contains(w.info.id)) return assign(w, *job, frame, index, false);
    }
  }
  // Nothing queued for it. An idle worker copies the oldest running slab of a frame whose queue
  // is empty: the frame's last slabs no longer wait on the slowest machine.
  if (!config_.endOfFrameDuplicates || !w.inFlight.empty()) return std::nullopt;
  for (JobState* job : active_) {
    if (!canTakeJob(w, *job)) continue;
    for (FrameState& frame : job->frames) {
      if (frame.stage != FrameStage::kRendering || !frame.queue.empty()) continue;
      const Attempt* oldest = nullptr;
      uint32_t best = 0;
      for (uint32_t i = 0; i < frame.slabs.size(); ++i) {
        const SlabState& s = frame.slabs[i];
        if (s.done || s.running() != 1 || s.failedOn.contains(w.info.id)) continue;
        const Attempt* a = s.oldestRunning();
        if (!oldest || a->order < oldest->order) {
          oldest = a;
          best = i;
        }
      }
      if (oldest) return assign(w, *job, frame, best, true);
    }
  }
  return std::nullopt;
}

Assignment Scheduler::assign(WorkerRegistry::Worker& w, JobState& job, FrameState& frame, uint32_t index,
                             bool duplicate) {
  SlabState& s = frame.slabs[index];
  if (s.queued) frame.unqueue(index);
  Attempt a;
  a.number = uint32_t(s.attempts.size() + 1);
  a.worker = w.info.id;
  a.order = nextAssignment_++;
  s.attempts.push_back(a);
  SlabKey key{job.id, frame.number, index};
  WorkerRegistry::assign(w, {key, a.number});
  if (job.phase == JobPhase::kQueued) job.phase = JobPhase::kRunning;
  return Assignment{w.info.id, std::move(key), s.spec.y0, s.spec.y1, a.number, duplicate};
}

ReportOutcome Scheduler::openReport(const std::string& worker, const SlabKey& key, uint32_t attempt,
                                    JobState*& job, Attempt*& a) {
  workers_.touch(worker, clock_.now());
  job = activeJob(key.job);
  a = reportedAttempt(worker, job, key, attempt);
  if (!a) return ReportOutcome::kUnknown;
  const SlabState& slab = *job->slab(key);
  if (slab.done || a->state == AttemptState::kCancelled) return ReportOutcome::kDuplicate;
  // A lost attempt (its worker was declared dead) still renders the same bytes: first valid wins.
  if (a->state != AttemptState::kRunning && a->state != AttemptState::kLost) return ReportOutcome::kUnknown;
  if (a->state == AttemptState::kRunning) workers_.release(worker, {key, attempt});
  return ReportOutcome::kAccepted;
}

Attempt* Scheduler::reportedAttempt(const std::string& worker, JobState* job, const SlabKey& key, uint32_t attempt) {
  SlabState* slab = job ? job->slab(key) : nullptr;
  Attempt* a = slab ? slab->attempt(attempt) : nullptr;
  return a && a->worker == worker ? a : nullptr;
}

std::vector<SlabKey> Scheduler::requeueLost(const std::vector<InFlightSlab>& lost) {
  std::map<std::string, std::vector<InFlightSlab>> byJob;
  for (const InFlightSlab& s : lost) {
    JobState* job = activeJob(s.slab.job);
    SlabState* slab = job ? job->slab(s.slab) : nullptr;
    Attempt* a = slab ? slab->attempt(s.attempt) : nullptr;
    if (!a || a->state != AttemptState::kRunning) continue;
    a->state = AttemptState::kLost;
    byJob[s.slab.job].push_back(s);
  }
  std::vector<SlabKey> requeued;
  for (const auto& [id, slabs] : byJob)
    for (SlabKey& k : requeue(*findJob(id), slabs)) requeued.push_back(std::move(k));
  return requeued;
}

std::vector<SlabKey> Scheduler::requeue(JobState& job, const std::vector<InFlightSlab>& slabs) {
  std::map<int32_t, std::vector<uint32_t>> byFrame;
  for (const InFlightSlab& s : slabs) byFrame[s.slab.frame].push_back(s.slab.slab);
  std::vector<SlabKey> out;
  for (auto& [frame, indices] : byFrame)
    for (uint32_t index : job.frame(frame)->requeueFront(std::move(indices))) out.push_back({job.id, frame, index});
  return out;
}

void Scheduler::cancelRunning(SlabState& slab, const SlabKey& key, const Attempt* except) {
  for (Attempt& o : slab.attempts) {
    if (&o == except || o.state != AttemptState::kRunning) continue;
    o.state = AttemptState::kCancelled;
    workers_.release(o.worker, {key, o.number});
    events_.push_back(CancelSlab{o.worker, key, o.number});
  }
}

void Scheduler::endJob(JobState& job, JobPhase phase, std::string error) {
  for (FrameState& frame : job.frames) {
    frame.queue.clear();
    for (uint32_t i = 0; i < frame.slabs.size(); ++i) cancelRunning(frame.slabs[i], {job.id, frame.number, i}, nullptr);
  }
  job.phase = phase;
  job.error = std::move(error);
  job.dropFrames();
  std::erase(active_, &job);
  switch (phase) {
    case JobPhase::kDone: events_.push_back(JobDone{job.id}); break;
    case JobPhase::kFailed: events_.push_back(JobFailed{job.id, job.error}); break;
    case JobPhase::kCancelled: events_.push_back(JobCancelled{job.id}); break;
    case JobPhase::kQueued:
    case JobPhase::kRunning: break;
  }
}

std::string Scheduler::waitingReason(const JobState& job) const {
  const bool queued = std::any_of(job.frames.begin(), job.frames.end(), [](const FrameState& f) { return !f.queue.empty(); });
  if (job.finished() || !queued) return "";
  std::vector<const WorkerRegistry::Worker*> willing;
  for (const WorkerRegistry::Worker* w : workers_.alive()) {
    if (canTakeJob(*w, job)) return "";  // someone can: it is only busy
    if (!job.refusedBy.contains(w->info.id)) willing.push_back(w);
  }
  if (workers_.alive().empty()) return "no worker alive";
  if (willing.empty()) return "every alive worker refused the job";
  for (const ShaderIdentity& sh : job.shaders) {
    const bool someone = std::any_of(willing.begin(), willing.end(), [&](const WorkerRegistry::Worker* w) {
      return w->hasShaders({sh});
    });
    if (!someone) return "no alive worker has shader '" + sh.name + "' (sha256 " + shortHex(sh.sha256) + "...)";
  }
  return "no alive worker has all of the job's shaders";
}

JobStatus Scheduler::statusOf(const JobState& job) const {
  JobStatus st;
  st.id = job.id;
  st.phase = job.phase;
  st.priority = job.priority;
  st.framesDone = job.framesWritten;
  st.framesTotal = job.framesTotal;
  st.slabsDone = job.slabsDone;
  st.slabsTotal = job.slabsTotal;
  for (const FrameState& f : job.frames)
    for (const SlabState& s : f.slabs) st.slabsInFlight += s.running();
  st.error = job.error;
  st.waiting = waitingReason(job);
  return st;
}

}  // namespace slabfarm::master
