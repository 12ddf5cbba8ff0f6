// ThreadPool (core/base/include/slabfarm/thread_pool.h): every item once, worker indices inside
// the bound, the bound itself (also above the core count), the caller as worker 0, nesting and
// concurrent callers without deadlock, exceptions, tasks that their waiter runs when no helper
// is free, a fork child (no helpers, no hang); FirstFailure's lowest-item rule; and render's
// parallelFor, which sets Embree's flush-to-zero around every item and gives the thread its
// own mode back.
#include "slabfarm/thread_pool.h"

#include <gtest/gtest.h>
#include <pmmintrin.h>
#include <sys/wait.h>
#include <unistd.h>
#include <xmmintrin.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "embree_device.h"
#include "parallel_for.h"
#include "slabfarm/first_failure.h"

namespace slabfarm {
namespace {

using namespace std::chrono_literals;

TEST(ThreadPool, RunsEveryItemOnceWithWorkersInsideTheBound) {
  ThreadPool pool;
  for (unsigned threads : {1u, 2u, 3u, 8u}) {
    std::vector<std::atomic<int>> runs(1000);
    std::atomic<unsigned> worstWorker{0};
    pool.parallelFor(runs.size(), threads, [&](size_t item, unsigned worker) {
      runs[item].fetch_add(1);
      unsigned w = worstWorker.load();
      while (worker > w && !worstWorker.compare_exchange_weak(w, worker)) {
      }
    });
    for (size_t i = 0; i < runs.size(); ++i) ASSERT_EQ(runs[i].load(), 1) << "item " << i << ", " << threads << " threads";
    EXPECT_LT(worstWorker.load(), threads);
  }
  pool.parallelFor(0, 4, [](size_t, unsigned) { FAIL() << "no items: fn is not called"; });
}

TEST(ThreadPool, OneThreadRunsOnTheCallerInOrder) {
  ThreadPool pool;
  std::vector<size_t> order;
  const std::thread::id caller = std::this_thread::get_id();
  pool.parallelFor(50, 1, [&](size_t item, unsigned worker) {
    EXPECT_EQ(worker, 0u);
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(item);
  });
  ASSERT_EQ(order.size(), 50u);
  for (size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
  EXPECT_EQ(pool.helperCount(), 0u);  // nothing started for a serial loop
}

TEST(ThreadPool, WorkerZeroIsTheCaller) {
  ThreadPool pool;
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> mismatches{0};
  pool.parallelFor(200, 4, [&](size_t, unsigned worker) {
    if ((worker == 0) != (std::this_thread::get_id() == caller)) ++mismatches;
  });
  EXPECT_EQ(mismatches.load(), 0);
}

// The most items running at once, each holding on until `together` run or `patience` passes.
unsigned peakConcurrency(ThreadPool& pool, size_t items, unsigned threads, unsigned together,
                         std::chrono::milliseconds patience) {
  std::atomic<unsigned> running{0}, peak{0};
  pool.parallelFor(items, threads, [&](size_t, unsigned) {
    const unsigned now = ++running;
    unsigned p = peak.load();
    while (now > p && !peak.compare_exchange_weak(p, now)) {
    }
    const auto deadline = std::chrono::steady_clock::now() + patience;
    while (peak.load() < together && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
    --running;
  });
  return peak.load();
}

TEST(ThreadPool, AnExplicitCountBoundsTheParallelism) {
  ThreadPool pool;
  // Asked for 3: never more than 3 at once, even with items waiting for a fourth.
  EXPECT_EQ(peakConcurrency(pool, 6, 3, 4, 100ms), 3u);
  // Above the core count the pool grows to the count, as one thread per worker did before.
  EXPECT_EQ(peakConcurrency(pool, 12, 6, 6, 5s), 6u);
  EXPECT_GE(pool.helperCount(), 5u);
}

TEST(ThreadPool, HelpersPersistAcrossCalls) {
  ThreadPool pool;
  pool.parallelFor(100, 4, [](size_t, unsigned) {});
  const size_t helpers = pool.helperCount();
  EXPECT_EQ(helpers, 3u);
  for (int k = 0; k < 20; ++k) pool.parallelFor(100, 4, [](size_t, unsigned) {});
  EXPECT_EQ(pool.helperCount(), helpers);  // no thread per call
}

TEST(ThreadPool, NestedLoopsAndConcurrentCallersFinish) {
  ThreadPool pool;
  std::atomic<int> total{0};
  auto outer = [&] {
    pool.parallelFor(8, 3, [&](size_t, unsigned) {
      pool.parallelFor(16, 3, [&](size_t, unsigned) { ++total; });
    });
  };
  std::vector<std::thread> callers;
  for (int t = 0; t < 3; ++t) callers.emplace_back(outer);
  outer();
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(total.load(), 4 * 8 * 16);
}

// Loops that run out of items while helpers wake for them, beside tasks (a helper woken for
// a loop that is gone by the time it looks must find nothing to do, not a task that is not there).
TEST(ThreadPool, ManyShortLoopsBesideTasks) {
  ThreadPool pool;
  std::atomic<int> items{0}, tasksRun{0};
  auto loops = [&] {
    for (int k = 0; k < 500; ++k) pool.parallelFor(3, 4, [&](size_t, unsigned) { ++items; });
  };
  std::thread other(loops);
  std::vector<ThreadPool::Task> tasks;
  for (int k = 0; k < 200; ++k) tasks.push_back(pool.run([&] { ++tasksRun; }));
  loops();
  other.join();
  for (ThreadPool::Task& t : tasks) t.wait();
  EXPECT_EQ(items.load(), 2 * 500 * 3);
  EXPECT_EQ(tasksRun.load(), 200);
}

TEST(ThreadPool, AnExceptionStopsTheLoopAndReachesTheCaller) {
  ThreadPool pool;
  for (unsigned threads : {1u, 4u}) {
    std::atomic<int> ran{0};
    std::atomic<bool> thrown{false};
    EXPECT_THROW(pool.parallelFor(10000, threads,
                                  [&](size_t item, unsigned) {
                                    ++ran;
                                    if (item == 10) {
                                      thrown = true;
                                      throw std::runtime_error("item 10");
                                    }
                                    // Later items wait for the throw, so the loop is still young.
                                    if (item > 10) {
                                      while (!thrown) std::this_thread::yield();
                                      std::this_thread::sleep_for(1ms);
                                    }
                                  }),
                 std::runtime_error);
    if (threads == 1) {
      EXPECT_EQ(ran.load(), 11);
    }
    EXPECT_LT(ran.load(), 100) << threads << " threads: items after the throw were not skipped";
  }
  // The pool still works.
  std::atomic<int> after{0};
  pool.parallelFor(100, 4, [&](size_t, unsigned) { ++after; });
  EXPECT_EQ(after.load(), 100);
}

TEST(ThreadPool, TasksRunAndTheirWaiterRunsThemWhenNoHelperIsFree) {
  ThreadPool pool;
  int value = 0;
  ThreadPool::Task t = pool.run([&] { value = 42; });
  t.wait();
  EXPECT_EQ(value, 42);

  // Keep every helper busy, then wait on a new task: the waiter runs it itself.
  std::atomic<bool> release{false};
  std::atomic<size_t> blocked{0};
  std::vector<ThreadPool::Task> blockers;
  blockers.push_back(pool.run([&] {
    ++blocked;
    while (!release) std::this_thread::sleep_for(1ms);
  }));
  const size_t helpers = pool.helperCount();
  while (blockers.size() < helpers)
    blockers.push_back(pool.run([&] {
      ++blocked;
      while (!release) std::this_thread::sleep_for(1ms);
    }));
  while (blocked.load() < helpers) std::this_thread::sleep_for(1ms);
  std::thread::id ranOn;
  ThreadPool::Task mine = pool.run([&] { ranOn = std::this_thread::get_id(); });
  mine.wait();
  EXPECT_EQ(ranOn, std::this_thread::get_id());
  release = true;
  for (ThreadPool::Task& b : blockers) b.wait();
}

TEST(ThreadPool, TaskErrorsReachTheWaiterAndDroppedHandlesWait) {
  ThreadPool pool;
  ThreadPool::Task failing = pool.run([] { throw std::runtime_error("task"); });
  EXPECT_THROW(failing.wait(), std::runtime_error);
  std::atomic<bool> done{false};
  {
    ThreadPool::Task dropped = pool.run([&] {
      std::this_thread::sleep_for(20ms);
      done = true;
    });
  }
  EXPECT_TRUE(done.load());
}

TEST(ThreadPool, AForkChildRunsLoopsAndTasksOnItsOwnThread) {
  ThreadPool& pool = ThreadPool::shared();
  pool.parallelFor(64, 3, [](size_t, unsigned) {});  // helpers exist (and wait) at the fork
  ASSERT_GE(pool.helperCount(), 2u);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::atomic<int> items{0}, elsewhere{0};
    const std::thread::id self = std::this_thread::get_id();
    pool.parallelFor(100, 4, [&](size_t, unsigned) {
      ++items;
      if (std::this_thread::get_id() != self) ++elsewhere;
    });
    int value = 0;
    ThreadPool::Task t = pool.run([&] { value = 7; });
    t.wait();
    ::_exit(items == 100 && elsewhere == 0 && value == 7 && pool.helperCount() == 0 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // The parent's pool is untouched.
  std::atomic<int> after{0};
  pool.parallelFor(100, 3, [&](size_t, unsigned) { ++after; });
  EXPECT_EQ(after.load(), 100);
}

TEST(FirstFailure, ReportsTheLowestFailingItemWhateverTheThreads) {
  ThreadPool pool;
  for (unsigned threads : {1u, 2u, 4u}) {
    for (int rep = 0; rep < 20; ++rep) {
      FirstFailure failures;
      pool.parallelFor(500, threads, [&](size_t item, unsigned) {
        if (failures.skip(item)) return;
        if (item % 97 == 13) failures.fail(item, Status::invalidArgument("item " + std::to_string(item)));
      });
      ASSERT_TRUE(failures.failed());
      EXPECT_EQ(failures.status().message(), "item 13") << threads << " threads";
    }
  }
  FirstFailure none;
  EXPECT_FALSE(none.failed());
  EXPECT_TRUE(none.status().isOk());
}

TEST(RenderParallelFor, EveryItemFlushesDenormalsAndTheThreadGetsItsModeBack) {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_OFF);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_OFF);
  std::atomic<int> without{0};
  for (unsigned threads : {1u, 3u})
    parallelFor(300, threads, [&](size_t, unsigned) {
      if (!flushDenormalsToZeroEnabled()) ++without;
    });
  EXPECT_EQ(without.load(), 0);
  EXPECT_FALSE(flushDenormalsToZeroEnabled());  // the caller's own mode again
  // The shared pool's helpers too: a task on them sees no flush-to-zero left over.
  std::atomic<int> leftOver{0};
  std::vector<ThreadPool::Task> tasks;
  for (int k = 0; k < 8; ++k)
    tasks.push_back(ThreadPool::shared().run([&] {
      if (flushDenormalsToZeroEnabled()) ++leftOver;
    }));
  for (ThreadPool::Task& t : tasks) t.wait();
  EXPECT_EQ(leftOver.load(), 0);
}

}  // namespace
}  // namespace slabfarm
