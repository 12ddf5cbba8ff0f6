// ResultIntake: tasks run off the caller's thread one at a time in the order given; at most
// `capacity` results are held (queued, running, finished and not taken), a submit beyond is
// refused and leaves the task with the caller; taking the finished makes room again; stop()
// waits for the task in flight and drops the queued ones.
#include "result_intake.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace slabfarm::master {
namespace {

using namespace std::chrono_literals;

// Tasks wait here until the test opens the gate.
struct Gate {
  std::mutex mutex;
  std::condition_variable changed;
  bool open = false;
  int entered = 0;
  void pass() {
    std::unique_lock<std::mutex> lock(mutex);
    ++entered;
    changed.notify_all();
    changed.wait(lock, [this] { return open; });
  }
  void release() {
    std::lock_guard<std::mutex> lock(mutex);
    open = true;
    changed.notify_all();
  }
  bool waitEntered(int n) {
    std::unique_lock<std::mutex> lock(mutex);
    return changed.wait_for(lock, 5s, [&] { return entered >= n; });
  }
};

std::vector<int> takeAll(ResultIntake<int>& q, size_t n) {
  std::vector<int> all;
  for (int i = 0; i < 1000 && all.size() < n; ++i) {
    for (int v : q.takeFinished()) all.push_back(v);
    if (all.size() < n) q.waitForFinished(5ms);
  }
  return all;
}

TEST(ResultIntake, HoldsAtMostItsCapacityAndRefusesBeyond) {
  ResultIntake<int> q(3);
  Gate gate;
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<bool> onCaller{false};
  for (int i = 0; i < 3; ++i) {
    std::function<int()> task = [&, i] {
      if (std::this_thread::get_id() == caller) onCaller = true;
      gate.pass();
      return i;
    };
    ASSERT_TRUE(q.submit(task)) << i;
  }
  ASSERT_TRUE(gate.waitEntered(1));
  EXPECT_TRUE(q.full());
  EXPECT_EQ(q.pending(), 3u);
  bool ran = false;
  std::function<int()> fourth = [&] {
    ran = true;
    return 3;
  };
  EXPECT_FALSE(q.submit(fourth)) << "a fourth result beyond the capacity of 3";
  EXPECT_TRUE(static_cast<bool>(fourth)) << "a refused task stays with the caller";
  gate.release();
  // Finished but not taken still count: the intake stays full until the loop takes them.
  ASSERT_TRUE(gate.waitEntered(3));
  std::this_thread::sleep_for(20ms);
  EXPECT_TRUE(q.full());
  const std::vector<int> done = takeAll(q, 3);
  EXPECT_EQ(done, (std::vector<int>{0, 1, 2}));
  EXPECT_FALSE(q.full());
  EXPECT_TRUE(q.submit(fourth));
  EXPECT_EQ(takeAll(q, 1), std::vector<int>{3});
  EXPECT_TRUE(ran);
  EXPECT_FALSE(onCaller.load());
}

TEST(ResultIntake, StopWaitsForTheTaskInFlightAndDropsTheQueued) {
  ResultIntake<int> q(8);
  Gate gate;
  std::atomic<int> started{0};
  for (int i = 0; i < 4; ++i) {
    std::function<int()> task = [&, i] {
      ++started;
      gate.pass();
      return i;
    };
    ASSERT_TRUE(q.submit(task));
  }
  ASSERT_TRUE(gate.waitEntered(1));
  std::thread releaser([&] {
    std::this_thread::sleep_for(50ms);
    gate.release();
  });
  q.stop();  // returns once task 0 finished
  releaser.join();
  EXPECT_EQ(started.load(), 1);
  EXPECT_EQ(q.takeFinished(), std::vector<int>{0});
  std::function<int()> late = [] { return 9; };
  EXPECT_FALSE(q.submit(late)) << "no submit after stop";
}

}  // namespace
}  // namespace slabfarm::master
