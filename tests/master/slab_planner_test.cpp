// planSlabs and slabsForFarm (slab_planner.h): equal-cost cuts within the row limits.
#include "slab_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "clock.h"
#include "scheduler.h"

namespace slabfarm::master {
namespace {

std::vector<uint32_t> heights(const std::vector<SlabSpec>& slabs) {
  std::vector<uint32_t> h;
  for (const SlabSpec& s : slabs) h.push_back(s.y1 - s.y0);
  return h;
}

// Slabs tile [0, rows) in order, each with the cost of its rows.
void expectTiles(const std::vector<SlabSpec>& slabs, const std::vector<double>& costs) {
  uint32_t next = 0;
  for (const SlabSpec& s : slabs) {
    EXPECT_EQ(s.y0, next);
    EXPECT_LT(s.y0, s.y1);
    EXPECT_DOUBLE_EQ(s.cost, std::accumulate(costs.begin() + s.y0, costs.begin() + s.y1, 0.0));
    next = s.y1;
  }
  EXPECT_EQ(next, costs.size());
}

TEST(SlabPlanner, AFlatCostGivesEqualSlabs) {
  const std::vector<double> flat(1080, 2.5);
  Result<std::vector<SlabSpec>> two = planSlabs(flat, {.targetSlabs = 2});
  ASSERT_TRUE(two.ok()) << two.status().message();
  EXPECT_EQ(heights(two.value()), (std::vector<uint32_t>{540, 540}));
  expectTiles(two.value(), flat);
  Result<std::vector<SlabSpec>> three = planSlabs(std::vector<double>(100, 1.0), {.targetSlabs = 3});
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(heights(three.value()), (std::vector<uint32_t>{33, 34, 33}));
}

TEST(SlabPlanner, AllZeroCostsCountAsFlat) {
  Result<std::vector<SlabSpec>> p = planSlabs(std::vector<double>(64, 0.0), {.targetSlabs = 4});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(heights(p.value()), (std::vector<uint32_t>{16, 16, 16, 16}));
}

TEST(SlabPlanner, AStepCostGivesThinExpensiveSlabs) {
  // Cheap sky above, rows nine times costlier below.
  std::vector<double> step(100, 1.0);
  std::fill(step.begin() + 50, step.end(), 9.0);
  Result<std::vector<SlabSpec>> p = planSlabs(step, {.targetSlabs = 4});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(heights(p.value()), (std::vector<uint32_t>{58, 14, 14, 14}));
  expectTiles(p.value(), step);
  for (const SlabSpec& s : p.value()) EXPECT_NEAR(s.cost, 125.0, 9.0);  // a row's cost off at most
}

TEST(SlabPlanner, ASkyOfNoCostGoesWithTheFirstSlab) {
  std::vector<double> costs(200, 0.0);
  std::fill(costs.begin() + 100, costs.end(), 1.0);
  Result<std::vector<SlabSpec>> p = planSlabs(costs, {.targetSlabs = 2});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(heights(p.value()), (std::vector<uint32_t>{150, 50}));
}

TEST(SlabPlanner, MaxRowsRaisesTheCountAndIsAlwaysKept) {
  std::vector<double> costs(100, 1.0);
  std::fill(costs.begin(), costs.begin() + 10, 1000.0);  // the cost sits in the top rows
  Result<std::vector<SlabSpec>> p = planSlabs(costs, {.targetSlabs = 2, .maxRows = 30});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p.value().size(), 4u);  // 100 rows need 4 slabs of at most 30
  for (uint32_t h : heights(p.value())) EXPECT_LE(h, 30u);
  expectTiles(p.value(), costs);
}

TEST(SlabPlanner, MinRowsLowersTheCountAndKeepsSlabsTall) {
  std::vector<double> costs(100, 1.0);
  std::fill(costs.begin() + 95, costs.end(), 1000.0);  // all the cost in the bottom 5 rows
  Result<std::vector<SlabSpec>> p = planSlabs(costs, {.targetSlabs = 8, .minRows = 20});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p.value().size(), 5u);  // 100 / 20
  for (uint32_t h : heights(p.value())) EXPECT_GE(h, 20u);
  expectTiles(p.value(), costs);
  // A frame shorter than minRows is one slab.
  Result<std::vector<SlabSpec>> small = planSlabs(std::vector<double>(7, 1.0), {.targetSlabs = 4, .minRows = 16});
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(heights(small.value()), (std::vector<uint32_t>{7}));
}

TEST(SlabPlanner, MoreSlabsWantedThanRowsGivesOneRowEach) {
  Result<std::vector<SlabSpec>> p = planSlabs(std::vector<double>{1, 2, 3}, {.targetSlabs = 10});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(heights(p.value()), (std::vector<uint32_t>{1, 1, 1}));
}

TEST(SlabPlanner, BadInputIsRefusedWithOneLine) {
  EXPECT_EQ(planSlabs({}, {}).status().message(), "slab plan: no rows");
  EXPECT_EQ(planSlabs(std::vector<double>{1, -1}, {}).status().message(),
            "slab plan: row 1: cost -1.000000 is not finite and >= 0");
  EXPECT_FALSE(planSlabs(std::vector<double>{1, std::nan("")}, {}).ok());
  EXPECT_FALSE(planSlabs(std::vector<double>{1}, {.targetSlabs = 0}).ok());
  EXPECT_EQ(planSlabs(std::vector<double>{1}, {.minRows = 5, .maxRows = 4}).status().message(),
            "slab plan: minRows 5 > maxRows 4");
}

TEST(SlabPlanner, GuidedSharesLeaveHalvingBatchesOfSmallSlabs) {
  // One big slab per slot, then batches of half of what is left, the last one the rest.
  const std::vector<double> shares = guidedShares(2, 0.1, 1080, 8);
  const std::vector<double> want{0.45, 0.45, 0.025, 0.025, 0.0125, 0.0125, 0.0125, 0.0125};
  ASSERT_EQ(shares.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(shares[i], want[i], 1e-12) << i;
  EXPECT_NEAR(std::accumulate(shares.begin(), shares.end(), 0.0), 1.0, 1e-12);
  // The demo's 360 rows: a batch of 0.0125 would be under 8 rows, so the rest is one batch.
  EXPECT_EQ(guidedShares(2, 0.1, 360, 8).size(), 6u);
  EXPECT_NEAR(guidedShares(2, 0.1, 360, 8).back(), 0.025, 1e-12);
  // No room for small slabs of minRows: the equal shares.
  EXPECT_EQ(guidedShares(2, 0.1, 64, 8), (std::vector<double>{0.5, 0.5}));
  EXPECT_EQ(guidedShares(3, 0.0, 10000, 8), (std::vector<double>(3, 1.0 / 3)));
  // At most kMaxTailBatches batches after the big slabs, however many rows.
  EXPECT_EQ(guidedShares(2, 0.1, 1000000, 1).size(), 2 + 2 * size_t(kMaxTailBatches));
  // Three slots: three big slabs, batches of three.
  EXPECT_EQ(guidedShares(3, 0.1, 2160, 8).size() % 3, 0u);
}

TEST(SlabPlanner, ATailShareCutsSmallSlabsAtTheFrameEnd) {
  const std::vector<double> flat(1600, 1.0);
  Result<std::vector<SlabSpec>> p = planSlabs(flat, {.targetSlabs = 2, .minRows = 8, .tailShare = 0.1});
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(heights(p.value()), (std::vector<uint32_t>{720, 720, 40, 40, 20, 20, 10, 10, 10, 10}));
  expectTiles(p.value(), flat);
  // With a costly band the shares are of cost, not rows: the big slabs still carry 90 %.
  std::vector<double> band(1600, 1.0);
  std::fill(band.begin() + 400, band.begin() + 800, 10.0);
  Result<std::vector<SlabSpec>> b = planSlabs(band, {.targetSlabs = 2, .minRows = 8, .tailShare = 0.1});
  ASSERT_TRUE(b.ok());
  expectTiles(b.value(), band);
  const double total = std::accumulate(band.begin(), band.end(), 0.0);
  EXPECT_NEAR(b.value()[0].cost / total, 0.45, 0.01);
  EXPECT_NEAR(b.value()[1].cost / total, 0.45, 0.01);
  for (size_t i = 3; i < b.value().size(); ++i) EXPECT_LE(b.value()[i].cost, b.value()[i - 1].cost + 1.0);
  // A count the row limits raise stays equal: 1600 rows of at most 100 are 16 slabs.
  Result<std::vector<SlabSpec>> capped = planSlabs(flat, {.targetSlabs = 2, .maxRows = 100, .tailShare = 0.1});
  ASSERT_TRUE(capped.ok());
  EXPECT_EQ(heights(capped.value()), std::vector<uint32_t>(16, 100));
  EXPECT_EQ(planSlabs(flat, {.tailShare = 1.0}).status().message(), "slab plan: tailShare 1.000000 is not in [0, 1)");
}

// When one frame's last slab ends, rendered by the real scheduler's pull on workers of the given
// speeds (cost units per second), each taking one slab at a time; no end-of-frame copies.
double frameEnd(const std::vector<SlabSpec>& slabs, const std::vector<double>& speeds) {
  FakeClock clock;
  Scheduler sched(clock, SchedulerConfig{.endOfFrameDuplicates = false});
  JobSpec spec;
  spec.frames.push_back(FrameSpec{0, slabs});
  EXPECT_TRUE(sched.submit(spec).ok());
  for (size_t w = 0; w < speeds.size(); ++w) {
    EXPECT_TRUE(sched.hello({"w" + std::to_string(w), 1, 1, {}}).isOk());
    EXPECT_TRUE(sched.requestWork("w" + std::to_string(w), 1));
  }
  struct Running {
    double end;
    Assignment a;
  };
  std::vector<Running> running;
  double now = 0;
  for (;;) {
    for (Assignment& a : sched.dispatch()) {
      const double speed = speeds[std::stoul(a.worker.substr(1))];
      running.push_back({now + slabs[a.slab.slab].cost / speed, std::move(a)});
    }
    if (running.empty()) return now;
    auto first = std::min_element(running.begin(), running.end(),
                                  [](const Running& x, const Running& y) { return x.end < y.end; });
    now = first->end;
    EXPECT_EQ(sched.slabDone(first->a.worker, first->a.slab, first->a.attempt), ReportOutcome::kAccepted);
    EXPECT_TRUE(sched.requestWork(first->a.worker, 1));
    running.erase(first);
  }
}

TEST(SlabPlanner, TheTailSlabsBalanceASlowerWorkerThroughThePull) {
  // 1080 rows of flat cost 1; one worker gets 80 % of the other's CPU (a shared machine).
  const std::vector<double> flat(1080, 1.0);
  const std::vector<double> speeds{1.0, 0.8};
  const double balanced = 1080 / 1.8;  // both busy to the end
  Result<std::vector<SlabSpec>> equal = planSlabs(flat, {.targetSlabs = 2, .minRows = 8});
  Result<std::vector<SlabSpec>> guided = planSlabs(flat, {.targetSlabs = 2, .minRows = 8, .tailShare = 0.1});
  ASSERT_TRUE(equal.ok() && guided.ok());
  // One slab each: the slower worker's half is the frame's end (25 % over balanced).
  EXPECT_DOUBLE_EQ(frameEnd(equal.value(), speeds), 540 / 0.8);
  // With the small slabs the faster worker takes more of them: within 2 % of balanced.
  const double end = frameEnd(guided.value(), speeds);
  EXPECT_LT(end, balanced * 1.02) << end;
  // Equal workers lose nothing to the small slabs.
  EXPECT_NEAR(frameEnd(guided.value(), {1.0, 1.0}), 540, 540 * 0.02);
}

TEST(SlabPlanner, AFlatShareSpreadsPartOfTheCostEvenly) {
  // All the cost in the top half: alone it cuts at the quarter; with half of it spread flat the
  // top rows cost 1.5 each and the bottom 0.5, so the cost is halved at row 33.
  std::vector<double> costs(100, 0.0);
  std::fill(costs.begin(), costs.begin() + 50, 2.0);
  Result<std::vector<SlabSpec>> plain = planSlabs(costs, {.targetSlabs = 2});
  Result<std::vector<SlabSpec>> mixed = planSlabs(costs, {.targetSlabs = 2, .flatShare = 0.5});
  ASSERT_TRUE(plain.ok() && mixed.ok());
  EXPECT_EQ(heights(plain.value()), (std::vector<uint32_t>{25, 75}));
  EXPECT_EQ(heights(mixed.value()), (std::vector<uint32_t>{33, 67}));
  EXPECT_NEAR(mixed.value()[0].cost + mixed.value()[1].cost, 100.0, 1e-9);  // the same total
  EXPECT_NEAR(mixed.value()[0].cost, 50.0, 1.0);
  // All flat: equal heights whatever the costs.
  Result<std::vector<SlabSpec>> flat = planSlabs(costs, {.targetSlabs = 4, .flatShare = 1.0});
  ASSERT_TRUE(flat.ok());
  EXPECT_EQ(heights(flat.value()), (std::vector<uint32_t>{25, 25, 25, 25}));
  EXPECT_EQ(planSlabs(costs, {.flatShare = -0.5}).status().message(), "slab plan: flatShare -0.500000 is not in [0, 1]");
}

TEST(SlabPlanner, SlabsForFarmFollowsThreadsNotWorkers) {
  EXPECT_EQ(slabsForFarm({}), 1u);
  const std::vector<FarmWorker> two{{1, 1}, {1, 1}};
  EXPECT_EQ(slabsForFarm(two), 2u);
  const std::vector<FarmWorker> mixed{{8, 1}, {2, 1}};  // the 8-thread worker takes four
  EXPECT_EQ(slabsForFarm(mixed), 5u);
  const std::vector<FarmWorker> inFlight{{4, 2}, {4, 0}};  // 0 slabs in flight counts as 1
  EXPECT_EQ(slabsForFarm(inFlight), 3u);
}

}  // namespace
}  // namespace slabfarm::master
