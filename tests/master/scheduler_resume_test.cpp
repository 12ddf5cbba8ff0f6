// Scheduler::resumeJob and reserveJobIds: a job the journal brings back keeps its id, its done
// slabs are not handed out again, its written frames never complete again, a frame whose
// slabs are all done asks to be written, and later submits never reuse an id.
#include <gtest/gtest.h>

#include <set>

#include "scheduler_test_support.h"

namespace slabfarm::master::testing {
namespace {

using ResumeTest = SchedulerTest;

TEST_F(ResumeTest, DoneSlabsAreNotDispatchedAgainAndWrittenFramesStayWritten) {
  const JobSpec spec = makeSpec(0, {{1, {1, 1}}, {2, {1, 1}}, {3, {1, 1}}});
  // Frame 1 written, frame 2 slab 0 done; frame 3 untouched.
  ASSERT_TRUE(sched.resumeJob("j4", spec, {{"j4", 2, 0}}, {1}).isOk());
  EXPECT_TRUE(sched.takeEvents().empty());
  std::optional<JobStatus> s = sched.jobStatus("j4");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->phase, JobPhase::kRunning);
  EXPECT_EQ(s->framesDone, 1u);
  EXPECT_EQ(s->slabsDone, 3u);
  expectConsistent();
  addWorker("w1", 10);
  std::set<SlabKey> given;
  for (const Assignment& a : sched.dispatch()) given.insert(a.slab);
  EXPECT_EQ(given, (std::set<SlabKey>{{"j4", 2, 1}, {"j4", 3, 0}, {"j4", 3, 1}}));
  expectConsistent();
  EXPECT_EQ(submit(makeSpec(0, {{1, {1}}})), "j5");  // after the resumed id
}

TEST_F(ResumeTest, AFrameWithEverySlabDoneAsksToBeWrittenAndTheLastFrameEndsTheJob) {
  ASSERT_TRUE(sched.resumeJob("j1", makeSpec(0, {{7, {1, 1}}}), {{"j1", 7, 0}, {"j1", 7, 1}}, {}).isOk());
  std::vector<FrameComplete> complete = eventsOf<FrameComplete>(sched.takeEvents());
  ASSERT_EQ(complete.size(), 1u);
  EXPECT_EQ(complete[0].frame, 7);
  ASSERT_TRUE(sched.frameWritten("j1", 7).isOk());
  EXPECT_EQ(eventsOf<JobDone>(sched.takeEvents()).size(), 1u);
}

TEST_F(ResumeTest, EveryFrameWrittenEndsTheJobAtOnce) {
  ASSERT_TRUE(sched.resumeJob("j2", makeSpec(0, {{1, {1}}}), {}, {1}).isOk());
  EXPECT_EQ(eventsOf<JobDone>(sched.takeEvents()).size(), 1u);
  EXPECT_EQ(sched.jobStatus("j2")->phase, JobPhase::kDone);
}

TEST_F(ResumeTest, ResumedJobsKeepTheirOrderAndReservedIdsAreSkipped) {
  ASSERT_TRUE(sched.resumeJob("j3", makeSpec(0, {{1, {1}}}), {}, {}).isOk());
  ASSERT_TRUE(sched.resumeJob("j1", makeSpec(0, {{1, {1}}}), {}, {}).isOk());
  sched.reserveJobIds(9);
  std::vector<JobStatus> jobs = sched.jobs();
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].id, "j1");
  EXPECT_EQ(jobs[1].id, "j3");
  addWorker("w1", 1);
  std::vector<Assignment> a = sched.dispatch();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].slab.job, "j1");  // first come, first served, as before the restart
  EXPECT_EQ(submit(makeSpec(0, {{1, {1}}})), "j9");
}

TEST_F(ResumeTest, BadIdsAndSlabsAreRefused) {
  const JobSpec spec = makeSpec(0, {{1, {1}}});
  EXPECT_EQ(sched.resumeJob("x1", spec, {}, {}).message(), "job x1: not a job id");
  EXPECT_EQ(sched.resumeJob("j1", spec, {{"j1", 1, 5}}, {}).message(), "j1 frame 1 slab 5: not a slab of the job");
  EXPECT_EQ(sched.resumeJob("j1", spec, {}, {4}).message(), "job j1 frame 4: not a frame of the job");
  ASSERT_TRUE(sched.resumeJob("j1", spec, {}, {}).isOk());
  EXPECT_EQ(sched.resumeJob("j1", spec, {}, {}).message(), "job j1: already known");
}

}  // namespace
}  // namespace slabfarm::master::testing
