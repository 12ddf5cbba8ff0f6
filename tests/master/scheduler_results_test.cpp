// Scheduler results: first valid wins, end-of-frame duplicates and the loser's cancel, unknown
// reports, three failures failing the frame with the worker's text, refusals, job cancel, frame
// completion and writing, and the status counts.
#include <gtest/gtest.h>

#include "scheduler_test_support.h"

namespace slabfarm::master::testing {
namespace {

using Results = SchedulerTest;

TEST_F(Results, EndOfFrameDuplicatesAndCancelOfTheLoser) {
  const std::string job = submit(makeSpec(0, {{1, {2, 1}}, {2, {1}}}));
  addWorker("w1", 0);
  addWorker("w2", 0);
  addWorker("w3", 0);
  addWorker("w4", 0);
  addWorker("w5", 0);
  const Assignment a = next("w1");  // frame 1 slab 0, the oldest in flight
  clock.advance(10ms);
  const Assignment b = next("w2");  // frame 1 slab 1: frame 1's queue is empty now
  clock.advance(10ms);
  const Assignment c = next("w3");  // frame 2 still has a queued slab: that, not a copy
  EXPECT_EQ(c.slab.frame, 2);
  EXPECT_FALSE(c.duplicate);
  const Assignment d = next("w4");  // nothing queued: a copy of the oldest in flight
  EXPECT_TRUE(d.duplicate);
  EXPECT_EQ(d.slab, a.slab);
  EXPECT_EQ(d.attempt, 2u);
  const Assignment e = next("w5");  // slab 0 has its one copy; slab 1 is next
  EXPECT_TRUE(e.duplicate);
  EXPECT_EQ(e.slab, b.slab);
  ASSERT_TRUE(sched.requestWork("w1", 1));  // busy: no copy for it, nor for a new idle one
  addWorker("w6", 1);
  std::vector<Assignment> none = sched.dispatch();
  // w6 may copy frame 2's only slab (frame 2's queue is empty too).
  ASSERT_EQ(none.size(), 1u);
  EXPECT_EQ(none[0].worker, "w6");
  EXPECT_EQ(none[0].slab, c.slab);
  expectConsistent();

  EXPECT_EQ(sched.slabDone("w4", d.slab, d.attempt), ReportOutcome::kAccepted);
  std::vector<CancelSlab> cancels = eventsOf<CancelSlab>(sched.takeEvents());
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].worker, "w1");
  EXPECT_EQ(cancels[0].slab, a.slab);
  EXPECT_EQ(cancels[0].attempt, 1u);
  EXPECT_EQ(sched.slabDone("w1", a.slab, a.attempt), ReportOutcome::kDuplicate);
  EXPECT_EQ(sched.slabFailed("w1", a.slab, a.attempt, "late"), ReportOutcome::kDuplicate);
  EXPECT_EQ(sched.slabDone("w4", d.slab, d.attempt), ReportOutcome::kDuplicate);  // sent twice
  EXPECT_EQ(sched.jobStatus(job)->slabsDone, 1u);
  expectConsistent();
}

TEST_F(Results, NoDuplicatesWhenDisabled) {
  SchedulerConfig config;
  config.endOfFrameDuplicates = false;
  Scheduler plain(clock, config);
  ASSERT_TRUE(plain.submit(makeSpec(0, {{1, {1}}})).ok());
  for (const char* w : {"w1", "w2"}) {
    ASSERT_TRUE(plain.hello({w, 1, 0, {}}).isOk());
    ASSERT_TRUE(plain.requestWork(w, 1));
  }
  EXPECT_EQ(plain.dispatch().size(), 1u);
}

TEST_F(Results, NoCopyForAWorkerTheSlabFailedOn) {
  submit(makeSpec(0, {{1, {1}}}));
  addWorker("w1", 0);
  addWorker("w2", 0);
  addWorker("w3", 0);
  const Assignment a = next("w1");
  EXPECT_EQ(sched.slabFailed("w1", a.slab, a.attempt, "oops"), ReportOutcome::kAccepted);
  const Assignment b = next("w2");
  ASSERT_TRUE(sched.requestWork("w1", 1));
  EXPECT_TRUE(sched.dispatch().empty());  // idle, but the slab failed on it
  const Assignment c = next("w3");
  EXPECT_TRUE(c.duplicate);
  EXPECT_EQ(c.attempt, 3u);
}

TEST_F(Results, UnknownReports) {
  const std::string job = submit(makeSpec(0, {{1, {1, 1}}}));
  addWorker("w1", 0);
  addWorker("w2", 0);
  const Assignment a = next("w1");
  EXPECT_EQ(sched.slabDone("w2", a.slab, a.attempt), ReportOutcome::kUnknown);  // not its attempt
  EXPECT_EQ(sched.slabDone("w1", a.slab, a.attempt + 1), ReportOutcome::kUnknown);
  EXPECT_EQ(sched.slabDone("w1", a.slab, 0), ReportOutcome::kUnknown);
  EXPECT_EQ(sched.slabDone("w1", {job, 1, 2}, 1), ReportOutcome::kUnknown);    // no slab 2
  EXPECT_EQ(sched.slabDone("w1", {job, 5, 0}, 1), ReportOutcome::kUnknown);    // no frame 5
  EXPECT_EQ(sched.slabDone("w1", {"j9", 1, 0}, 1), ReportOutcome::kUnknown);   // no job j9
  EXPECT_EQ(sched.slabDone("w1", {job, 1, 1 - a.slab.slab}, 1), ReportOutcome::kUnknown);  // never assigned
  EXPECT_EQ(sched.slabFailed("w1", a.slab, a.attempt, "x"), ReportOutcome::kAccepted);
  EXPECT_EQ(sched.slabDone("w1", a.slab, a.attempt), ReportOutcome::kUnknown);  // it failed, it said
  EXPECT_EQ(sched.workerRefused("ghost", job, "who?"), ReportOutcome::kUnknown);
  EXPECT_EQ(std::string(reportOutcomeName(ReportOutcome::kDuplicate)), "duplicate");
  expectConsistent();
}

TEST_F(Results, ThreeFailuresOnThreeWorkersFailTheFrameWithTheText) {
  const std::string job = submit(makeSpec(0, {{12, {1, 1, 1, 9}}, {13, {1}}}));
  for (const char* w : {"w1", "w2", "w3", "w4"}) addWorker(w, 0);
  const Assignment first = next("w1");
  ASSERT_EQ(first.slab, (SlabKey{job, 12, 3}));
  EXPECT_EQ(first.y0, 48u);
  EXPECT_EQ(sched.slabFailed("w1", first.slab, 1, "shader 'glow': EIShaderFillLayers returned 5"),
            ReportOutcome::kAccepted);
  std::vector<SlabRequeued> rq = eventsOf<SlabRequeued>(sched.takeEvents());
  ASSERT_EQ(rq.size(), 1u);
  EXPECT_EQ(rq[0].slab, first.slab);
  EXPECT_EQ(rq[0].reason, "failed on w1: shader 'glow': EIShaderFillLayers returned 5");

  // Never to w1 again: it gets another slab, w2 gets the failed one (front of its frame).
  const Assignment other = next("w1");
  EXPECT_NE(other.slab, first.slab);
  const Assignment second = next("w2");
  EXPECT_EQ(second.slab, first.slab);
  EXPECT_EQ(second.attempt, 2u);
  EXPECT_EQ(sched.slabFailed("w2", second.slab, 2, "out of memory"), ReportOutcome::kAccepted);
  const Assignment third = next("w3");
  EXPECT_EQ(third.slab, first.slab);
  sched.takeEvents();
  EXPECT_EQ(sched.slabFailed("w3", third.slab, 3, "segfault in glow\nstack: ..."), ReportOutcome::kAccepted);

  std::vector<Event> ev = sched.takeEvents();
  std::vector<JobFailed> failed = eventsOf<JobFailed>(ev);
  ASSERT_EQ(failed.size(), 1u);
  const std::string text = "frame 12 slab 3 (rows 48-64) failed on 3 workers: segfault in glow";
  EXPECT_EQ(failed[0].error, text);
  // In-flight slabs of the job are cancelled, queued ones dropped.
  std::vector<CancelSlab> cancels = eventsOf<CancelSlab>(ev);
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].worker, "w1");
  EXPECT_EQ(cancels[0].slab, other.slab);
  std::optional<JobStatus> st = sched.jobStatus(job);
  EXPECT_EQ(st->phase, JobPhase::kFailed);
  EXPECT_EQ(st->error, text);
  EXPECT_EQ(sched.slabDone("w1", other.slab, other.attempt), ReportOutcome::kUnknown);
  ASSERT_TRUE(sched.requestWork("w4", 4));
  EXPECT_TRUE(sched.dispatch().empty());
  EXPECT_FALSE(sched.slab(first.slab).has_value());
  expectConsistent();
}

TEST_F(Results, FewerAliveWorkersThanFailuresFailsSooner) {
  const std::string job = submit(makeSpec(0, {{1, {1}}}));
  addWorker("w1", 0);
  addWorker("w2", 0);
  const Assignment a = next("w1");
  EXPECT_EQ(sched.slabFailed("w1", a.slab, a.attempt, "bad"), ReportOutcome::kAccepted);
  EXPECT_EQ(sched.jobStatus(job)->phase, JobPhase::kRunning);  // w2 may still render it
  const Assignment b = next("w2");
  EXPECT_EQ(sched.slabFailed("w2", b.slab, b.attempt, "bad again"), ReportOutcome::kAccepted);
  EXPECT_EQ(sched.jobStatus(job)->error, "frame 1 slab 0 (rows 0-16) failed on 2 workers: bad again");
}

TEST_F(Results, FailureWhileACopyRunsDoesNotRequeue) {
  const std::string job = submit(makeSpec(0, {{1, {1}}}));
  addWorker("w1", 0);
  addWorker("w2", 0);
  addWorker("w3", 0);
  const Assignment a = next("w1");
  const Assignment copy = next("w2");
  ASSERT_TRUE(copy.duplicate);
  sched.takeEvents();
  EXPECT_EQ(sched.slabFailed("w1", a.slab, a.attempt, ""), ReportOutcome::kAccepted);
  EXPECT_TRUE(eventsOf<SlabRequeued>(sched.takeEvents()).empty());
  ASSERT_TRUE(sched.requestWork("w3", 1));
  std::vector<Assignment> more = sched.dispatch();  // w3 may copy w2's (now only) attempt
  ASSERT_EQ(more.size(), 1u);
  EXPECT_TRUE(more[0].duplicate);
  EXPECT_EQ(sched.slabDone("w2", copy.slab, copy.attempt), ReportOutcome::kAccepted);
  EXPECT_EQ(sched.jobStatus(job)->slabsDone, 1u);
  expectConsistent();
}

TEST_F(Results, RefusalBarsTheWorkerAndFailsTheJobWhenNobodyIsLeft) {
  const ShaderIdentity glow = shader("glow", 7);
  const std::string job = submit(makeSpec(5, {{1, {1, 1}}}, {glow}));
  const std::string other = submit(makeSpec(0, {{1, {1}}}));
  addWorker("w1", 0, {glow});
  addWorker("w2", 0, {glow});
  const Assignment a = next("w1");
  ASSERT_EQ(a.slab.job, job);
  EXPECT_EQ(sched.workerRefused("w1", job, "shader 'glow': this worker's glow.so differs"), ReportOutcome::kAccepted);
  std::vector<SlabRequeued> rq = eventsOf<SlabRequeued>(sched.takeEvents());
  ASSERT_EQ(rq.size(), 1u);
  EXPECT_EQ(rq[0].reason, "refused by w1: shader 'glow': this worker's glow.so differs");
  EXPECT_EQ(sched.jobStatus(job)->phase, JobPhase::kRunning);  // w2 can still take it
  // w1 gets the lower-priority job, never j1 again.
  EXPECT_EQ(next("w1").slab.job, other);
  ASSERT_TRUE(sched.requestWork("w1", 1));
  EXPECT_TRUE(sched.dispatch().empty());

  const Assignment b = next("w2");
  EXPECT_EQ(b.slab, a.slab);
  EXPECT_EQ(sched.workerRefused("w2", job, "shader 'glow': this worker has no glow.so"), ReportOutcome::kAccepted);
  std::vector<JobFailed> failed = eventsOf<JobFailed>(sched.takeEvents());
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].error, "no worker can take the job: w2 refused it: shader 'glow': this worker has no glow.so");
  EXPECT_EQ(sched.workerRefused("w2", job, "again"), ReportOutcome::kUnknown);
  expectConsistent();
}

TEST_F(Results, CancelJob) {
  const std::string job = submit(makeSpec(0, {{1, {3, 2, 1}}}));
  addWorker("w1", 2);
  std::vector<Assignment> a = sched.dispatch();
  ASSERT_EQ(a.size(), 2u);
  ASSERT_TRUE(sched.cancelJob(job).isOk());
  std::vector<Event> ev = sched.takeEvents();
  EXPECT_EQ(eventsOf<CancelSlab>(ev).size(), 2u);
  ASSERT_EQ(eventsOf<JobCancelled>(ev).size(), 1u);
  EXPECT_EQ(sched.jobStatus(job)->phase, JobPhase::kCancelled);
  EXPECT_EQ(sched.jobStatus(job)->slabsInFlight, 0u);
  EXPECT_EQ(sched.workers()[0].slabsInFlight, 0u);
  EXPECT_EQ(sched.slabDone("w1", a[0].slab, a[0].attempt), ReportOutcome::kUnknown);
  ASSERT_TRUE(sched.requestWork("w1", 4));
  EXPECT_TRUE(sched.dispatch().empty());  // its queued slab was dropped
  EXPECT_EQ(sched.cancelJob(job).message(), "job j1: already cancelled");
  EXPECT_EQ(sched.cancelJob("j7").message(), "job j7: no such job");
  expectConsistent();
}

TEST_F(Results, FramesCompleteThenWrittenThenJobDoneWithStatusCounts) {
  const std::string job = submit(makeSpec(3, {{1, {1, 2}}, {2, {1}}}));
  std::optional<JobStatus> st = sched.jobStatus(job);
  EXPECT_EQ(st->phase, JobPhase::kQueued);
  EXPECT_EQ(st->priority, 3);
  EXPECT_EQ(st->framesTotal, 2u);
  EXPECT_EQ(st->slabsTotal, 3u);
  addWorker("w1", 3);
  std::vector<Assignment> a = sched.dispatch();
  ASSERT_EQ(a.size(), 3u);
  st = sched.jobStatus(job);
  EXPECT_EQ(st->phase, JobPhase::kRunning);
  EXPECT_EQ(st->slabsInFlight, 3u);

  EXPECT_EQ(sched.slabDone("w1", a[2].slab, a[2].attempt), ReportOutcome::kAccepted);  // frame 2
  std::vector<FrameComplete> fc = eventsOf<FrameComplete>(sched.takeEvents());
  ASSERT_EQ(fc.size(), 1u);
  EXPECT_EQ(fc[0].frame, 2);
  EXPECT_EQ(sched.frameWritten(job, 1).message(), "job j1 frame 1: not complete (0 of 2 slabs done)");
  EXPECT_EQ(sched.frameWritten(job, 9).message(), "job j1 frame 9: no such frame");
  ASSERT_TRUE(sched.frameWritten(job, 2).isOk());
  EXPECT_EQ(sched.frameWritten(job, 2).message(), "job j1 frame 2: already written");

  EXPECT_EQ(sched.slabDone("w1", a[0].slab, a[0].attempt), ReportOutcome::kAccepted);
  EXPECT_TRUE(eventsOf<FrameComplete>(sched.takeEvents()).empty());
  st = sched.jobStatus(job);
  EXPECT_EQ(st->slabsDone, 2u);
  EXPECT_EQ(st->framesDone, 1u);
  EXPECT_EQ(st->slabsInFlight, 1u);
  EXPECT_EQ(sched.slabDone("w1", a[1].slab, a[1].attempt), ReportOutcome::kAccepted);
  EXPECT_EQ(eventsOf<FrameComplete>(sched.takeEvents()).size(), 1u);
  ASSERT_TRUE(sched.frameWritten(job, 1).isOk());
  std::vector<JobDone> done = eventsOf<JobDone>(sched.takeEvents());
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].job, job);
  st = sched.jobStatus(job);
  EXPECT_EQ(st->phase, JobPhase::kDone);
  EXPECT_EQ(st->framesDone, 2u);
  EXPECT_EQ(st->slabsDone, 3u);
  EXPECT_EQ(sched.frameWritten(job, 1).message(), "job j1 frame 1: the job is done");
  EXPECT_EQ(sched.jobs().size(), 1u);
  EXPECT_FALSE(sched.jobStatus("j2").has_value());
  expectConsistent();
}

TEST_F(Results, FrameFailedFailsTheJob) {
  const std::string job = submit(makeSpec(0, {{4, {1}}, {5, {1}}}));
  addWorker("w1", 2);
  std::vector<Assignment> a = sched.dispatch();
  ASSERT_EQ(sched.slabDone("w1", a[0].slab, a[0].attempt), ReportOutcome::kAccepted);
  ASSERT_TRUE(sched.frameFailed(job, 4, "out/shot_0004.psd: No space left on device").isOk());
  std::vector<Event> ev = sched.takeEvents();
  std::vector<JobFailed> failed = eventsOf<JobFailed>(ev);
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].error, "frame 4: out/shot_0004.psd: No space left on device");
  EXPECT_EQ(eventsOf<CancelSlab>(ev).size(), 1u);  // frame 5's slab
  EXPECT_FALSE(sched.frameFailed(job, 5, "again").isOk());
}

TEST_F(Results, SlabLookupForTheSocketLoop) {
  const std::string job = submit(makeSpec(0, {{1, {1, 1}}}));
  std::optional<SlabSpec> s = sched.slab({job, 1, 1});
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->y0, 16u);
  EXPECT_EQ(s->y1, 32u);
  EXPECT_FALSE(sched.slab({job, 1, 2}).has_value());
  EXPECT_FALSE(sched.slab({job, 2, 0}).has_value());
}

}  // namespace
}  // namespace slabfarm::master::testing
