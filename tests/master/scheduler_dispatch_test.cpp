// Scheduler dispatch: priority then FIFO, frames in order, costliest slabs first, pull only,
// credits as a level capped by maxSlabsInFlight, round robin between ready workers, shader
// requirements, and the status note of a job nobody alive can take.
#include <gtest/gtest.h>

#include "scheduler_test_support.h"

namespace slabfarm::master::testing {
namespace {

using Dispatch = SchedulerTest;

TEST_F(Dispatch, HigherPriorityFirstThenFifo) {
  const std::string low = submit(makeSpec(0, {{1, {1}}}));
  const std::string highA = submit(makeSpec(5, {{1, {1}}}));
  const std::string highB = submit(makeSpec(5, {{1, {9}}}));  // costlier, but later
  const std::string mid = submit(makeSpec(2, {{1, {1}}}));
  EXPECT_EQ(low, "j1");
  EXPECT_EQ(mid, "j4");
  addWorker("w1", 0);
  std::vector<std::string> order;
  for (int i = 0; i < 4; ++i) order.push_back(next("w1").slab.job);
  EXPECT_EQ(order, (std::vector<std::string>{highA, highB, mid, low}));
  expectConsistent();
}

TEST_F(Dispatch, FramesInGivenOrderCostliestSlabFirst) {
  const std::string job = submit(makeSpec(0, {{7, {1, 5, 3, 5}}, {2, {2, 8}}}));
  addWorker("w1", 6);
  std::vector<Assignment> a = sched.dispatch();
  ASSERT_EQ(a.size(), 6u);
  std::vector<std::pair<int32_t, uint32_t>> got;
  for (const Assignment& x : a) got.push_back({x.slab.frame, x.slab.slab});
  // Equal costs (slabs 1 and 3) keep row order.
  EXPECT_EQ(got, (std::vector<std::pair<int32_t, uint32_t>>{{7, 1}, {7, 3}, {7, 2}, {7, 0}, {2, 1}, {2, 0}}));
  EXPECT_EQ(a[0].y0, 16u);
  EXPECT_EQ(a[0].y1, 32u);
  EXPECT_EQ(a[0].attempt, 1u);
  EXPECT_FALSE(a[0].duplicate);
  EXPECT_EQ(a[0].worker, "w1");
  EXPECT_EQ(a[0].slab.job, job);
}

TEST_F(Dispatch, PullOnly) {
  submit(makeSpec(0, {{1, {1, 1}}}));
  EXPECT_FALSE(sched.requestWork("stranger", 4));  // never said hello
  EXPECT_TRUE(sched.dispatch().empty());
  addWorker("w1", 0);  // hello alone grants nothing
  EXPECT_TRUE(sched.dispatch().empty());
  ASSERT_TRUE(sched.requestWork("w1", 1));
  EXPECT_EQ(sched.dispatch().size(), 1u);
  EXPECT_TRUE(sched.dispatch().empty());  // the credit is used
}

TEST_F(Dispatch, CreditsAreALevelCappedByMaxInFlight) {
  const std::string job = submit(makeSpec(0, {{1, {1, 1, 1, 1, 1, 1, 1, 1}}}));
  addWorker("w1", 0);
  ASSERT_TRUE(sched.requestWork("w1", 3));
  ASSERT_TRUE(sched.requestWork("w1", 3));  // repeated: still 3, not 6
  EXPECT_EQ(sched.dispatch().size(), 3u);

  addWorker("w2", 0, {}, /*maxInFlight=*/2);
  ASSERT_TRUE(sched.requestWork("w2", 5));
  std::vector<Assignment> a = sched.dispatch();
  ASSERT_EQ(a.size(), 2u);
  ASSERT_TRUE(sched.requestWork("w2", 5));  // sent before it saw its slabs: no room
  EXPECT_TRUE(sched.dispatch().empty());
  EXPECT_EQ(sched.slabDone("w2", a[0].slab, a[0].attempt), ReportOutcome::kAccepted);
  EXPECT_EQ(sched.dispatch().size(), 1u);  // one slot freed, the open credits allow it
  EXPECT_EQ(sched.jobStatus(job)->slabsInFlight, 5u);
  expectConsistent();
}

TEST_F(Dispatch, RoundRobinEarliestAskerFirst) {
  submit(makeSpec(0, {{1, {4, 3, 2, 1}}}));
  addWorker("w2", 0);
  addWorker("w1", 0);
  ASSERT_TRUE(sched.requestWork("w2", 2));  // w2 asked first
  ASSERT_TRUE(sched.requestWork("w1", 2));
  std::vector<Assignment> a = sched.dispatch();
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0].worker, "w2");
  EXPECT_EQ(a[0].slab.slab, 0u);
  EXPECT_EQ(a[1].worker, "w1");
  EXPECT_EQ(a[1].slab.slab, 1u);
  EXPECT_EQ(a[2].worker, "w2");
  EXPECT_EQ(a[3].worker, "w1");
}

TEST_F(Dispatch, OnlyWorkersWithTheJobsShaders) {
  const ShaderIdentity glow = shader("glow", 0xab);
  const std::string job = submit(makeSpec(0, {{1, {1}}}, {glow}));
  const std::string plain = submit(makeSpec(0, {{1, {1}}}));
  addWorker("w1", 2, {shader("glow", 0xcd)});  // same name, other bytes
  std::vector<Assignment> a = sched.dispatch();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].slab.job, plain);
  EXPECT_EQ(sched.jobStatus(job)->waiting, "no alive worker has shader 'glow' (sha256 ab000000...)");
  EXPECT_EQ(sched.jobStatus(plain)->waiting, "");

  addWorker("w2", 1, {shader("depth", 1), glow});
  a = sched.dispatch();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].worker, "w2");
  EXPECT_EQ(a[0].slab.job, job);
}

TEST_F(Dispatch, WaitingReasons) {
  const ShaderIdentity glow = shader("glow", 1), depth = shader("depth", 2);
  const std::string job = submit(makeSpec(0, {{1, {1}}}, {glow, depth}));
  EXPECT_EQ(sched.jobStatus(job)->waiting, "no worker alive");
  addWorker("w1", 0, {glow});
  addWorker("w2", 0, {depth});
  EXPECT_EQ(sched.jobStatus(job)->waiting, "no alive worker has all of the job's shaders");
  addWorker("w3", 0, {glow, depth});
  EXPECT_EQ(sched.jobStatus(job)->waiting, "");  // w3 could: it only has no credit
}

TEST_F(Dispatch, SubmitRejectsABadSpec) {
  Result<std::string> r = sched.submit(makeSpec(0, {}));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "job: no frames");
  EXPECT_EQ(submit(makeSpec(0, {{1, {1}}})), "j1");  // a refused spec takes no id
}

}  // namespace
}  // namespace slabfarm::master::testing
