// Scheduler: the master's pure scheduling logic (no sockets, no protobuf). The socket loop turns
// each inbound message into one call here, calls dispatch() and tick() from its poll loop, and
// turns the returned assignments and the events of takeEvents() into messages. docs/master.md
// states every rule; in short:
//
//   - Jobs: highest priority first, then submission order; within a job its frames in the order
//     given; within a frame the costliest slabs first. Re-queued slabs go to the front of their
//     frame's queue.
//   - Pull only: a worker gets slabs only up to the credits of its last WorkRequest (capped by
//     its hello's maxSlabsInFlight), never a job whose shaders it lacks or that it refused, never
//     a slab that already failed on it.
//   - Liveness: any call naming a worker counts as heard. tick() declares a worker dead after
//     deadAfter of silence; its in-flight slabs go back to the queue at once; it gets nothing
//     until it says hello again.
//   - Results: the first valid result of a slab wins, including a late one from an attempt
//     whose worker was declared dead; the others running are cancelled. Results for ended jobs
//     or for attempts never assigned are unknown.
//   - Failures: a failed slab is re-queued, but not to that worker; when it has failed on
//     maxFailures different workers (or on every alive worker that could take it) its frame,
//     and with it the job, fails with the last error.
//   - End of frame: a worker with credits, nothing in flight and no queued slab it could take
//     gets a duplicate of the oldest in-flight slab (one running copy only) of a frame whose
//     queue is empty.
//
// Errors: Status results are one line naming the job or worker ("job j7: no such job").
// Ownership: borrows the Clock (must outlive the scheduler); owns everything else.
// Thread contract: not synchronised; one thread (the socket loop) makes every call.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "clock.h"
#include "job_spec.h"
#include "job_state.h"
#include "scheduler_events.h"
#include "slab_key.h"
#include "slabfarm/status.h"
#include "worker_registry.h"

namespace slabfarm::master {

struct SchedulerConfig {
  std::chrono::milliseconds deadAfter{3000};  // 3 missed 1 s heartbeats
  uint32_t maxFailures = 3;                   // different workers a slab may fail on
  bool endOfFrameDuplicates = true;
};

struct Assignment {
  std::string worker;
  SlabKey slab;
  uint32_t y0 = 0, y1 = 0;
  uint32_t attempt = 0;    // 1, 2, ... per slab
  bool duplicate = false;  // an end-of-frame copy of a slab still running elsewhere
};

// What a report from a worker amounted to. The caller keeps a slab's data only on kAccepted.
enum class ReportOutcome {
  kAccepted,   // recorded (for slabDone: this result is the slab's)
  kDuplicate,  // the slab already has its result: ignore
  kUnknown,    // no such assignment, or its job ended: ignore
};
const char* reportOutcomeName(ReportOutcome o);  // "accepted", "duplicate", "unknown"

struct JobStatus {
  std::string id;
  JobPhase phase = JobPhase::kQueued;
  int32_t priority = 0;
  uint32_t framesDone = 0, framesTotal = 0;  // frames written
  uint64_t slabsDone = 0, slabsTotal = 0;    // slabs with an accepted result
  uint32_t slabsInFlight = 0;
  std::string error;    // why it failed
  std::string waiting;  // why queued slabs are not moving, when no alive worker can take them
};

class Scheduler {
 public:
  using time_point = Clock::time_point;

  explicit Scheduler(const Clock& clock, SchedulerConfig config = {});
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  // ---- jobs (client commands)
  // Validates the spec (validateJobSpec) and queues it; returns its id ("j1", "j2", ...).
  Result<std::string> submit(const JobSpec& spec);
  // Drops its queued slabs, cancels its in-flight ones, emits JobCancelled. Errors: unknown job,
  // job already ended.
  Status cancelJob(const std::string& job);
  // A job the master's journal brings back after a restart (journal_replay.h): queued under its
  // old id `id` ("j<N>"), its `done` slabs marked done (no result to wait for), its `written`
  // frames written (all their slabs done, never complete again); a frame whose slabs are all
  // done but not written emits FrameComplete, so the caller must hold those slabs already.
  // Every job resumed or reserved keeps later submits off its id (see reserveJobIds). Errors:
  // the spec (validateJobSpec), a bad or taken id, a slab or frame the spec does not have.
  Status resumeJob(const std::string& id, const JobSpec& spec, const std::vector<SlabKey>& done,
                   const std::vector<int32_t>& written);
  // Later submits get ids from j<next> on (never below what they would get anyway): ids of the
  // journal's ended jobs are not reused.
  void reserveJobIds(uint64_t next) { nextJob_ = std::max(nextJob_, next); }

  // ---- workers (one call per inbound message)
  // (Re)registers a worker: alive, no credits until its WorkRequest. A worker still alive here
  // restarted: its in-flight slabs are lost the way a death loses them (WorkerDied).
  Status hello(const WorkerInfo& info);
  // Any message from the worker. Returns whether it is known and alive (otherwise the caller
  // should ask it to say hello).
  bool heartbeat(const std::string& worker);
  // WorkRequest: the worker can take `credits` slabs now. Returns false if unknown or dead.
  bool requestWork(const std::string& worker, uint32_t credits);
  // Hands queued slabs (and end-of-frame duplicates) to workers with credits.
  std::vector<Assignment> dispatch();
  ReportOutcome slabDone(const std::string& worker, const SlabKey& slab, uint32_t attempt);
  // `error` is the worker's text; only its first line is kept.
  ReportOutcome slabFailed(const std::string& worker, const SlabKey& slab, uint32_t attempt, std::string_view error);
  // The worker will not render `job` (e.g. it lacks a shader): it never gets the job again, its
  // slabs of the job are re-queued; the job fails if no alive worker is left that could take it.
  ReportOutcome workerRefused(const std::string& worker, const std::string& job, std::string_view reason);
  // Declares silent workers dead. Call at least every deadAfter / 10 or at nextDeadline().
  void tick();
  // When tick() would next declare a worker dead if nobody speaks (a poll timeout); none if no
  // worker is alive.
  std::optional<time_point> nextDeadline() const;

  // ---- frames (the caller's assembly after FrameComplete)
  // REQUIRES the frame was complete; errors name the job and frame. The last frame -> JobDone.
  Status frameWritten(const std::string& job, int32_t frame);
  // The job fails with "frame N: <error>".
  Status frameFailed(const std::string& job, int32_t frame, std::string_view error);

  // ---- queries
  std::optional<JobStatus> jobStatus(const std::string& job) const;
  std::vector<JobStatus> jobs() const;  // in submission order
  std::vector<WorkerStatus> workers() const;
  // A job's book (frames, slabs, attempts), read-only, for the HTTP side's snapshot
  // (master_snapshot.h); null for an unknown job. An ended job's book has no frames left.
  const JobState* book(const std::string& job) const { return findJob(job); }
  // The rows and cost of a slab of a job that has not ended.
  std::optional<SlabSpec> slab(const SlabKey& key) const;
  // Every event since the last call, oldest first.
  std::vector<Event> takeEvents();
  // Checks the book's invariants (every unfinished slab queued or running, the workers'
  // in-flight sets match the running attempts, no running attempt on a dead or refusing worker,
  // counters right). For tests and debug logging; returns the first violation found.
  Status checkConsistency() const;

 private:
  JobState* findJob(const std::string& id);
  const JobState* findJob(const std::string& id) const;
  JobState* activeJob(const std::string& id);
  bool canTakeJob(const WorkerRegistry::Worker& w, const JobState& job) const;
  bool anyoneCanTake(const JobState& job, const SlabState* slab) const;
  std::optional<Assignment> pickFor(WorkerRegistry::Worker& w);
  Assignment assign(WorkerRegistry::Worker& w, JobState& job, FrameState& frame, uint32_t index, bool duplicate);
  // Looks up the attempt a report names; null if it does not match an assignment.
  Attempt* reportedAttempt(const std::string& worker, JobState* job, const SlabKey& key, uint32_t attempt);
  // What slabDone and slabFailed share: the worker was heard; finds the reported attempt and,
  // when the report still counts (kAccepted: running, or lost to a death, and the slab not
  // done), takes it off the worker. Otherwise the outcome to return.
  ReportOutcome openReport(const std::string& worker, const SlabKey& key, uint32_t attempt, JobState*& job,
                           Attempt*& a);
  // Marks lost attempts (dead or restarted worker) and re-queues the slabs nobody else runs.
  std::vector<SlabKey> requeueLost(const std::vector<InFlightSlab>& lost);
  // Re-queues a job's slabs at the front of their frames; returns those queued.
  std::vector<SlabKey> requeue(JobState& job, const std::vector<InFlightSlab>& slabs);
  void cancelRunning(SlabState& slab, const SlabKey& key, const Attempt* except);
  void endJob(JobState& job, JobPhase phase, std::string error);
  std::string waitingReason(const JobState& job) const;
  JobStatus statusOf(const JobState& job) const;

  const Clock& clock_;
  SchedulerConfig config_;
  WorkerRegistry workers_;
  std::vector<std::unique_ptr<JobState>> jobs_;  // submission order
  std::unordered_map<std::string, JobState*> byId_;
  std::vector<JobState*> active_;  // not ended, by priority then submission
  uint64_t nextJob_ = 1;
  uint64_t nextAssignment_ = 1;
  std::vector<Event> events_;
};

}  // namespace slabfarm::master
