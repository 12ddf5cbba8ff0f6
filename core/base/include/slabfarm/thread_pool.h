// ThreadPool: the process's one set of persistent helper threads, for every parallel loop
// (the slab renderer's trace, resolve and encode steps) and every background task (the PSD
// writer's channel encoding ahead of the file). Threads are started on first need and kept, so
// a slab no longer pays for starting and joining its threads.
//
// Contract of parallelFor(count, threads, fn) — the one the renderer's determinism rests on:
//   - fn(item, worker) runs exactly once for every item of [0, count); the call returns when
//     all have run. Items are taken in increasing order from a shared counter, but which thread
//     runs which item varies from run to run: fn must write only to places owned by its item,
//     or by its worker index. The pool never combines results, so summation orders are the
//     caller's (nothing is added across items unless the caller does it after the call).
//   - At most `threads` threads run items at once (0 = one per core, resolveThreadCount): the
//     caller, always worker 0, and up to threads - 1 helpers, each with its own worker index
//     in 1..threads-1 for the whole call. An explicit count above the core count still gets
//     that many threads (the pool grows to it), as the thread-per-call code it replaced did.
//   - The caller works on its own items instead of only waiting, so a loop always finishes
//     even when every helper is busy: calls from several threads at once, and a parallelFor
//     inside fn (nested), are safe and cannot deadlock.
//   - An exception fn throws stops the loop (items not yet taken are skipped) and is rethrown
//     to the caller once no item is running. The project's code returns Status instead; this
//     only keeps a stray std::bad_alloc from taking a helper thread down.
//   - Threads keep their thread-local state from item to item (scratch buffers, MXCSR): fn
//     that needs a floating-point mode sets it per item and restores it (render's
//     parallel_for.h does, for Embree's flush-to-zero). Helpers start in the default
//     floating-point environment (round to nearest, no flush-to-zero), whoever started them.
//
// Tasks: run(fn) queues fn for the first free helper and returns a handle; Task::wait()
// returns once fn has run, and runs it on the waiting thread itself when no helper has started
// it yet — so waiting never deadlocks, even when no helper is free. The caller bounds how many
// tasks it keeps in flight (the PSD writer keeps `threads`).
//
// Ownership: shared() is the process's pool, created on first use and deliberately never
// destroyed (its helpers block in a condition variable until the process ends), so threads
// that still render while static destructors run cannot find it gone. fork(): in the child
// the shared pool has no helpers and starts none (a pthread_atfork handler), so its loops and
// tasks run on the calling thread; a task a parent's helper was running never finishes there. Tests may build their
// own pools; a pool's destructor joins its helpers. REQUIRES for ~ThreadPool: no call in flight.
// Thread contract: every member may be called from any thread at any time.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace slabfarm {

// The threads a "threads" setting means: the value itself, or one per core when 0.
unsigned resolveThreadCount(unsigned threads);

class ThreadPool {
 public:
  class Task;

  // The process's pool (see above).
  static ThreadPool& shared();

  ThreadPool() = default;  // no helpers until a call needs them
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Runs fn(item, worker) for item in [0, count) on at most `threads` threads; see above.
  void parallelFor(std::size_t count, unsigned threads,
                   const std::function<void(std::size_t item, unsigned worker)>& fn);

  // Queues fn for a helper; the returned handle waits for it (see above).
  Task run(std::function<void()> fn);

  // The helper threads started so far (for tests).
  std::size_t helperCount() const;

 private:
  struct Loop;
  struct TaskState;

  void ensureHelpers(std::size_t count);  // REQUIRES: mutex_ held
  void restartInForkChild();               // the shared pool's fork handler in the child
  Loop* joinableLoop();                    // REQUIRES: mutex_ held
  void helperMain();
  // Takes and runs the loop's items until none is left; what fn threw, if it did.
  static std::exception_ptr runItems(Loop& loop, unsigned worker);

  mutable std::mutex mutex_;
  std::condition_variable wake_;  // helpers wait here for a loop to join or a task
  bool stopping_ = false;
  bool forkChild_ = false;  // this process is a fork child of the one that started helpers_
  std::vector<std::thread> helpers_;
  std::vector<Loop*> loops_;  // loops in flight that may still take helpers, oldest first
  std::deque<std::shared_ptr<TaskState>> tasks_;
};

// A queued task (move-only). Destroying a handle waits for its task like wait(), but drops an
// exception it threw.
class ThreadPool::Task {
 public:
  Task() = default;
  Task(Task&&) noexcept = default;
  Task& operator=(Task&& other) noexcept;
  ~Task();

  // Returns once the task has run (running it here if no helper has started it); rethrows what
  // it threw. REQUIRES: a handle from run(), waited at most once.
  void wait();

 private:
  friend class ThreadPool;
  explicit Task(std::shared_ptr<TaskState> state) : state_(std::move(state)) {}
  void finish() noexcept;
  std::shared_ptr<TaskState> state_;
};

}  // namespace slabfarm
