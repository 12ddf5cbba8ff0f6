// Scheduler::checkConsistency (scheduler.h): the book's invariants, checked from the workers'
// side (their in-flight sets) and from the jobs' (each frame's queue and slabs), then both
// sides against each other. The simulation calls it after every step (docs/master.md).
#include <algorithm>
#include <set>

#include "scheduler.h"

namespace slabfarm::master {
namespace {

Status bad(const std::string& m) { return Status::invalidArgument("scheduler: " + m); }

// Slab `i` of frame `f`: queued or running but not both, done with exactly one winner (or none,
// resumed from the journal), at most
// two copies running, each on an alive worker that has not refused the job and lists it.
Status checkSlab(const JobState& job, const FrameState& f, uint32_t i, bool inQueue, const WorkerRegistry& workers,
                 size_t& runningTotal) {
  const SlabState& s = f.slabs[i];
  const std::string where = describe({job.id, f.number, i});
  const uint32_t running = s.running();
  const auto won =
      std::count_if(s.attempts.begin(), s.attempts.end(), [](const Attempt& a) { return a.state == AttemptState::kWon; });
  if (s.queued != inQueue) return bad(where + ": queued flag disagrees with the queue");
  if (s.done) {
    // A slab the journal brought back done (Scheduler::resumeJob) has no attempt at all.
    const bool resumed = s.attempts.empty();
    if ((won != 1 && !resumed) || running || s.queued) return bad(where + ": done but not exactly one winner, or still out");
  } else {
    if (won) return bad(where + ": has a winner but is not done");
    if (!s.queued && running == 0) return bad(where + ": lost (neither queued nor running)");
    if (s.queued && running) return bad(where + ": both queued and running");
  }
  if (running > 2) return bad(where + ": more than one duplicate running");
  for (const Attempt& a : s.attempts) {
    if (a.state != AttemptState::kRunning) continue;
    const WorkerRegistry::Worker* w = workers.find(a.worker);
    if (!w || !w->alive) return bad(where + ": running on dead worker " + a.worker);
    if (job.refusedBy.contains(a.worker)) return bad(where + ": running on refusing worker " + a.worker);
    if (!w->inFlight.contains({{job.id, f.number, i}, a.number}))
      return bad(where + ": running on " + a.worker + " but not in its in-flight set");
    ++runningTotal;
  }
  return Status::ok();
}

// A frame's queue (each slab once) and slabs, its done count and stage; adds its done slabs.
Status checkFrame(const JobState& job, const FrameState& f, const WorkerRegistry& workers, size_t& runningTotal,
                  uint64_t& done) {
  const std::string where = job.id + " frame " + std::to_string(f.number);
  std::set<uint32_t> inQueue;
  for (uint32_t i : f.queue)
    if (i >= f.slabs.size() || !inQueue.insert(i).second) return bad(where + ": bad queue");
  uint32_t frameDone = 0;
  for (uint32_t i = 0; i < f.slabs.size(); ++i) {
    if (Status st = checkSlab(job, f, i, inQueue.contains(i), workers, runningTotal); !st.isOk()) return st;
    frameDone += f.slabs[i].done ? 1 : 0;
  }
  if (frameDone != f.slabsDone) return bad(where + ": done count");
  if ((f.stage == FrameStage::kRendering) != (frameDone < f.slabs.size()))
    return bad(where + ": stage disagrees with its slabs");
  done += frameDone;
  return Status::ok();
}

}  // namespace

Status Scheduler::checkConsistency() const {
  // Every in-flight entry of a worker is a running attempt of an active job, and the reverse.
  size_t inFlightTotal = 0;
  for (const auto& [id, w] : workers_.all()) {
    if (!w.alive && !w.inFlight.empty()) return bad("dead worker " + id + " has slabs in flight");
    if (w.info.maxSlabsInFlight && w.inFlight.size() > w.info.maxSlabsInFlight)
      return bad("worker " + id + " has more slabs in flight than its cap");
    for (const InFlightSlab& s : w.inFlight) {
      const JobState* job = findJob(s.slab.job);
      if (!job || job->finished()) return bad("worker " + id + " has " + describe(s.slab) + " of an ended job");
      const SlabState* slab = job->slab(s.slab);
      const Attempt* a = slab ? slab->attempt(s.attempt) : nullptr;
      if (!a || a->worker != id || a->state != AttemptState::kRunning)
        return bad("worker " + id + " has " + describe(s.slab) + " attempt " + std::to_string(s.attempt) +
                   " in flight, not running there");
    }
    inFlightTotal += w.inFlight.size();
  }
  size_t runningTotal = 0;
  std::vector<const JobState*> expectActive;
  for (const auto& job : jobs_) {
    if (job->finished()) {
      if (!job->frames.empty()) return bad("ended job " + job->id + " keeps its frames");
      continue;
    }
    expectActive.push_back(job.get());
    uint64_t done = 0;
    uint32_t written = 0;
    for (const FrameState& f : job->frames) {
      if (Status st = checkFrame(*job, f, workers_, runningTotal, done); !st.isOk()) return st;
      written += f.stage == FrameStage::kWritten;
    }
    if (done != job->slabsDone || written != job->framesWritten) return bad(job->id + ": counters");
  }
  if (runningTotal != inFlightTotal) return bad("running attempts and in-flight sets differ");
  std::vector<const JobState*> sorted = expectActive;
  std::stable_sort(sorted.begin(), sorted.end(), [](const JobState* a, const JobState* b) { return a->priority > b->priority; });
  if (!std::equal(sorted.begin(), sorted.end(), active_.begin(), active_.end())) return bad("active job order");
  return Status::ok();
}

}  // namespace slabfarm::master
