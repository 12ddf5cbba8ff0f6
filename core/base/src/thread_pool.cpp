// ThreadPool: persistent helpers, loops shared by the caller and helpers, tasks that the waiter
// runs itself when no helper took them (see thread_pool.h).
#include "slabfarm/thread_pool.h"

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <cfenv>
#include <new>
#include <system_error>

namespace slabfarm {

// One parallelFor in flight; lives on its caller's stack. Guarded by the pool's mutex except
// `next`, the item counter, which every participant advances.
struct ThreadPool::Loop {
  std::size_t count = 0;
  const std::function<void(std::size_t, unsigned)>* fn = nullptr;
  std::atomic<std::size_t> next{0};
  unsigned helpersWanted = 0;  // threads - 1
  unsigned helpersJoined = 0;  // worker indices 1..helpersJoined are taken (never reused)
  unsigned helpersRunning = 0;
  std::exception_ptr error;    // the first exception fn threw
  std::condition_variable done;  // the caller waits here for helpersRunning == 0
};

struct ThreadPool::TaskState {
  enum : int { kPending, kRunning, kDone };
  std::function<void()> fn;
  std::atomic<int> phase{kPending};
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable done;

  // Runs fn unless another thread already claimed it; true when this thread ran it.
  bool runIfPending() {
    int expected = kPending;
    if (!phase.compare_exchange_strong(expected, kRunning)) return false;
    try {
      fn();
    } catch (...) {
      error = std::current_exception();
    }
    fn = nullptr;  // drop what it captured now, not when the last handle goes
    std::lock_guard<std::mutex> lock(mutex);
    phase = kDone;
    done.notify_all();
    return true;
  }
};

unsigned resolveThreadCount(unsigned threads) {
  if (threads > 0) return threads;
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? n : 1;
}

namespace {
ThreadPool* gShared = nullptr;  // set once, by shared()
}  // namespace

ThreadPool& ThreadPool::shared() {
  static ThreadPool* pool = [] {
    gShared = new ThreadPool();  // never destroyed: see thread_pool.h
    // A child of fork() has only the forking thread: the mutex is held across the fork so its
    // state is whole, and the child starts over without the parent's helpers.
    pthread_atfork([] { gShared->mutex_.lock(); }, [] { gShared->mutex_.unlock(); },
                   [] { gShared->restartInForkChild(); });
    return gShared;
  }();
  return *pool;
}

void ThreadPool::restartInForkChild() {
  // The std::thread objects name threads the child does not have: set aside, never joined or
  // destroyed (that would terminate). No new ones either (POSIX allows a fork child of a
  // threaded process little before exec): the child's loops and tasks run on their callers.
  new std::vector<std::thread>(std::move(helpers_));
  forkChild_ = true;
  loops_.clear();  // loops of the parent's other threads
  tasks_.clear();  // not started; a child that waits for one runs it itself
  // The parent's helpers may have been waiting: the condition variable's state still counts
  // them, and signalling it could block for good. A fresh one, unused so far.
  new (&wake_) std::condition_variable();
  mutex_.unlock();  // held since the prepare handler, by this same thread
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

std::size_t ThreadPool::helperCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return helpers_.size();
}

void ThreadPool::ensureHelpers(std::size_t count) {
  while (!forkChild_ && helpers_.size() < count) {
    try {
      helpers_.emplace_back([this] { helperMain(); });
    } catch (const std::system_error&) {
      return;  // no thread to be had: the callers do the work themselves
    }
  }
}

ThreadPool::Loop* ThreadPool::joinableLoop() {
  for (Loop* loop : loops_)
    if (loop->helpersJoined < loop->helpersWanted && loop->next.load(std::memory_order_relaxed) < loop->count)
      return loop;
  return nullptr;
}

std::exception_ptr ThreadPool::runItems(Loop& loop, unsigned worker) {
  for (std::size_t i = loop.next.fetch_add(1, std::memory_order_relaxed); i < loop.count;
       i = loop.next.fetch_add(1, std::memory_order_relaxed)) {
    try {
      (*loop.fn)(i, worker);
    } catch (...) {
      loop.next.store(loop.count, std::memory_order_relaxed);  // the others take no more items
      return std::current_exception();
    }
  }
  return nullptr;
}

void ThreadPool::helperMain() {
  // A new thread inherits its creator's floating-point environment (MXCSR on x86-64), and a
  // helper may be started from inside a render item with flush-to-zero on: start from the
  // default instead, so a helper's own mode does not depend on who started it.
  std::fesetenv(FE_DFL_ENV);
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || !tasks_.empty() || joinableLoop() != nullptr; });
    if (stopping_) return;
    if (Loop* loop = joinableLoop()) {
      const unsigned worker = ++loop->helpersJoined;
      ++loop->helpersRunning;
      lock.unlock();
      const std::exception_ptr error = runItems(*loop, worker);
      lock.lock();
      if (error && !loop->error) loop->error = error;
      // Notified under the mutex: the caller cannot leave (and destroy `loop`) before it
      // reacquires the mutex, after this thread is done with the loop.
      if (--loop->helpersRunning == 0) loop->done.notify_one();
      continue;
    }
    // The loop that woke this helper may have run out of items since (`next` moves without
    // the mutex): then there may be nothing to do after all.
    if (tasks_.empty()) continue;
    std::shared_ptr<TaskState> task = std::move(tasks_.front());
    tasks_.pop_front();
    lock.unlock();
    task->runIfPending();
    task.reset();
    lock.lock();
  }
}

void ThreadPool::parallelFor(std::size_t count, unsigned threads,
                             const std::function<void(std::size_t item, unsigned worker)>& fn) {
  if (count == 0) return;
  const std::size_t participants = std::min<std::size_t>(resolveThreadCount(threads), count);
  if (participants <= 1) {
    for (std::size_t i = 0; i < count; ++i) fn(i, 0);
    return;
  }
  Loop loop;
  loop.count = count;
  loop.fn = &fn;
  loop.helpersWanted = unsigned(participants - 1);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ensureHelpers(participants - 1);
    loops_.push_back(&loop);
  }
  for (std::size_t k = 0; k + 1 < participants; ++k) wake_.notify_one();
  std::exception_ptr error = runItems(loop, 0);
  std::unique_lock<std::mutex> lock(mutex_);
  // (Gone already only in a fork child that forked from inside fn.)
  if (auto it = std::find(loops_.begin(), loops_.end(), &loop); it != loops_.end()) loops_.erase(it);
  loop.done.wait(lock, [&] { return loop.helpersRunning == 0; });
  if (!error) error = loop.error;
  lock.unlock();
  if (error) std::rethrow_exception(error);
}

ThreadPool::Task ThreadPool::run(std::function<void()> fn) {
  auto state = std::make_shared<TaskState>();
  state->fn = std::move(fn);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Enough helpers for the machine; more tasks than that wait for one or for their waiter.
    ensureHelpers(std::max<std::size_t>(resolveThreadCount(0), 2) - 1);
    tasks_.push_back(state);
  }
  wake_.notify_one();
  return Task(std::move(state));
}

ThreadPool::Task& ThreadPool::Task::operator=(Task&& other) noexcept {
  if (this != &other) {
    finish();
    state_ = std::move(other.state_);
  }
  return *this;
}

ThreadPool::Task::~Task() { finish(); }

void ThreadPool::Task::finish() noexcept {
  if (!state_) return;
  try {
    wait();
  } catch (...) {
    // A handle dropped without wait(): nobody asked for the error.
  }
}

void ThreadPool::Task::wait() {
  if (!state_) return;
  std::shared_ptr<TaskState> state = std::move(state_);
  if (!state->runIfPending()) {
    std::unique_lock<std::mutex> lock(state->mutex);
    state->done.wait(lock, [&] { return state->phase.load() == TaskState::kDone; });
  }
  if (state->error) std::rethrow_exception(state->error);
}

}  // namespace slabfarm
