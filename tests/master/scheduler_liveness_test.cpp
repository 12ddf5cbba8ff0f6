// Scheduler liveness: death after deadAfter of silence re-queues at once (front of the frame),
// any message counts as heard, a dead worker gets nothing until hello, a restart (hello while
// alive) loses its slabs, and a dead worker's late result: it wins if nothing else has, and is
// a duplicate otherwise.
#include <gtest/gtest.h>

#include "scheduler_test_support.h"

namespace slabfarm::master::testing {
namespace {

using Liveness = SchedulerTest;

TEST_F(Liveness, DeadAfterThreeSecondsOfSilenceSlabsRequeuedAtOnce) {
  const std::string job = submit(makeSpec(0, {{1, {1, 9, 5}}}));
  addWorker("w1", 0);
  addWorker("w2", 0);
  const Assignment a = next("w1");
  EXPECT_EQ(a.slab.slab, 1u);  // the costliest
  ASSERT_EQ(sched.nextDeadline(), clock.now() + 3s);

  clock.advance(1s);
  EXPECT_TRUE(sched.heartbeat("w1"));
  clock.advance(1s);
  EXPECT_TRUE(sched.heartbeat("w1"));  // last heard at t = 2 s: dead at t = 5 s
  clock.advance(2s);
  EXPECT_TRUE(sched.heartbeat("w2"));
  clock.advance(999ms);
  sched.tick();
  EXPECT_TRUE(eventsOf<WorkerDied>(sched.takeEvents()).empty());
  EXPECT_EQ(sched.nextDeadline(), clock.now() + 1ms);
  clock.advance(1ms);
  sched.tick();
  std::vector<WorkerDied> died = eventsOf<WorkerDied>(sched.takeEvents());
  ASSERT_EQ(died.size(), 1u);
  EXPECT_EQ(died[0].worker, "w1");
  EXPECT_EQ(died[0].requeued, (std::vector<SlabKey>{{job, 1, 1}}));

  // The re-queued slab is in front of its frame and gets attempt 2.
  const Assignment b = next("w2");
  EXPECT_EQ(b.slab, a.slab);
  EXPECT_EQ(b.attempt, 2u);

  // Dead: nothing for it, calls say so, until it says hello again.
  EXPECT_FALSE(sched.requestWork("w1", 4));
  EXPECT_FALSE(sched.heartbeat("w1"));
  EXPECT_TRUE(sched.dispatch().empty());
  std::vector<WorkerStatus> ws = sched.workers();
  ASSERT_EQ(ws.size(), 2u);
  EXPECT_FALSE(ws[0].alive);
  EXPECT_EQ(ws[0].slabsInFlight, 0u);
  EXPECT_TRUE(ws[1].alive);
  EXPECT_EQ(ws[1].slabsInFlight, 1u);
  addWorker("w1", 1);
  EXPECT_EQ(sched.dispatch().size(), 1u);
  expectConsistent();
}

TEST_F(Liveness, AnyMessageCountsAsHeard) {
  submit(makeSpec(0, {{1, {1, 1, 1}}}));
  addWorker("w1", 0);
  const Assignment a = next("w1");
  clock.advance(2500ms);
  EXPECT_EQ(sched.slabDone("w1", a.slab, a.attempt), ReportOutcome::kAccepted);
  clock.advance(2500ms);
  ASSERT_TRUE(sched.requestWork("w1", 1));
  clock.advance(2500ms);
  EXPECT_EQ(sched.workerRefused("w1", "j99", "no such job here"), ReportOutcome::kUnknown);
  clock.advance(2500ms);
  sched.tick();
  EXPECT_TRUE(eventsOf<WorkerDied>(sched.takeEvents()).empty());
  EXPECT_EQ(sched.workers()[0].millisecondsSinceHeard, 2500);
}

TEST_F(Liveness, DeathRequeuesSeveralSlabsCostliestFirstInFront) {
  const std::string job = submit(makeSpec(0, {{1, {1, 2, 3, 4, 5, 6}}}));
  addWorker("w1", 3);
  ASSERT_EQ(sched.dispatch().size(), 3u);  // slabs 5, 4, 3
  clock.advance(3s);
  sched.tick();
  std::vector<WorkerDied> died = eventsOf<WorkerDied>(sched.takeEvents());
  ASSERT_EQ(died.size(), 1u);
  EXPECT_EQ(died[0].requeued.size(), 3u);
  addWorker("w2", 6);
  std::vector<Assignment> a = sched.dispatch();
  ASSERT_EQ(a.size(), 6u);
  std::vector<uint32_t> order;
  for (const Assignment& x : a) order.push_back(x.slab.slab);
  EXPECT_EQ(order, (std::vector<uint32_t>{5, 4, 3, 2, 1, 0}));
  EXPECT_EQ(a[0].attempt, 2u);
  EXPECT_EQ(a[3].attempt, 1u);
}

TEST_F(Liveness, ConfigurableDeadTime) {
  SchedulerConfig config;
  config.deadAfter = 500ms;
  Scheduler quick(clock, config);
  ASSERT_TRUE(quick.hello({"w1", 1, 0, {}}).isOk());
  clock.advance(499ms);
  quick.tick();
  EXPECT_TRUE(quick.workers()[0].alive);
  clock.advance(1ms);
  quick.tick();
  EXPECT_FALSE(quick.workers()[0].alive);
  EXPECT_EQ(eventsOf<WorkerDied>(quick.takeEvents()).size(), 1u);
  EXPECT_FALSE(quick.nextDeadline().has_value());  // nobody alive
}

TEST_F(Liveness, LateResultOfTheDeadIsADuplicateOnceTheRerunWon) {
  const std::string job = submit(makeSpec(0, {{1, {1}}}));
  addWorker("w1", 0);
  addWorker("w2", 0);
  const Assignment a = next("w1");
  clock.advance(2s);
  sched.heartbeat("w2");
  clock.advance(1s);
  sched.tick();  // w1 dead
  const Assignment b = next("w2");
  EXPECT_EQ(sched.slabDone("w2", b.slab, b.attempt), ReportOutcome::kAccepted);
  EXPECT_EQ(sched.slabDone("w1", a.slab, a.attempt), ReportOutcome::kDuplicate);
  EXPECT_EQ(eventsOf<FrameComplete>(sched.takeEvents()).size(), 1u);
  EXPECT_EQ(sched.jobStatus(job)->slabsDone, 1u);
}

TEST_F(Liveness, LateResultOfTheDeadWinsWhileTheRerunRuns) {
  const std::string job = submit(makeSpec(0, {{1, {1}}}));
  addWorker("w1", 0);
  addWorker("w2", 0);
  const Assignment a = next("w1");
  clock.advance(2s);
  sched.heartbeat("w2");
  clock.advance(1s);
  sched.tick();
  const Assignment b = next("w2");
  sched.takeEvents();
  // Same bytes whoever rendered them: first valid wins, the rerun is cancelled.
  EXPECT_EQ(sched.slabDone("w1", a.slab, a.attempt), ReportOutcome::kAccepted);
  std::vector<Event> ev = sched.takeEvents();
  std::vector<CancelSlab> cancels = eventsOf<CancelSlab>(ev);
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].worker, "w2");
  EXPECT_EQ(cancels[0].slab, b.slab);
  EXPECT_EQ(cancels[0].attempt, b.attempt);
  EXPECT_EQ(eventsOf<FrameComplete>(ev).size(), 1u);
  EXPECT_EQ(sched.slabDone("w2", b.slab, b.attempt), ReportOutcome::kDuplicate);
  EXPECT_FALSE(sched.workers()[0].alive);  // a result does not revive it
  expectConsistent();
}

TEST_F(Liveness, LateResultOfTheDeadTakesItsSlabOutOfTheQueue) {
  const std::string job = submit(makeSpec(0, {{1, {1, 2}}}));
  addWorker("w1", 0);
  const Assignment a = next("w1");
  clock.advance(3s);
  sched.tick();
  EXPECT_EQ(sched.slabDone("w1", a.slab, a.attempt), ReportOutcome::kAccepted);
  addWorker("w1", 4);
  std::vector<Assignment> rest = sched.dispatch();
  ASSERT_EQ(rest.size(), 1u);  // only the other slab: the re-queued one is done
  EXPECT_NE(rest[0].slab, a.slab);
  expectConsistent();
}

TEST_F(Liveness, HelloWhileAliveIsARestart) {
  const std::string job = submit(makeSpec(0, {{1, {1, 2}}}));
  addWorker("w1", 2);
  ASSERT_EQ(sched.dispatch().size(), 2u);
  addWorker("w1", 0);  // restarted: it forgot both
  std::vector<WorkerDied> died = eventsOf<WorkerDied>(sched.takeEvents());
  ASSERT_EQ(died.size(), 1u);
  EXPECT_EQ(died[0].requeued, (std::vector<SlabKey>{{job, 1, 1}, {job, 1, 0}}));
  ASSERT_TRUE(sched.requestWork("w1", 2));
  std::vector<Assignment> again = sched.dispatch();
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(again[0].attempt, 2u);
  addWorker("w1", 0);  // a hello with nothing in flight is no death
  addWorker("w2", 0);
  sched.takeEvents();
  addWorker("w2", 0);
  EXPECT_TRUE(eventsOf<WorkerDied>(sched.takeEvents()).empty());
  EXPECT_FALSE(sched.hello({"", 1, 0, {}}).isOk());
}

}  // namespace
}  // namespace slabfarm::master::testing
