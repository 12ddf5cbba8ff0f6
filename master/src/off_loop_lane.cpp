// OffLoopLane (see off_loop_lane.h).
#include "off_loop_lane.h"

#include <exception>

namespace slabfarm::master {

bool OffLoopLane::submit(Step step) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ || heldLocked() >= capacity_) return false;
    queue_.push_back(std::move(step));
    if (serving_) return true;  // the running serve() takes it
    serving_ = true;
  }
  // The previous task's handle waits for its serve() to return: it already cleared serving_,
  // so that is a matter of microseconds, never a step.
  task_ = ThreadPool::shared().run([this] { serve(); });
  return true;
}

void OffLoopLane::serve() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!queue_.empty()) {
    Step step = std::move(queue_.front());
    queue_.pop_front();
    stepping_ = true;
    lock.unlock();
    Then then;
    try {
      then = step();
    } catch (const std::exception&) {
      // The steps return Status; this keeps a stray bad_alloc from taking the helper down. The
      // message's sender gets no answer (its request times out).
    }
    step = nullptr;  // the message it held goes now
    lock.lock();
    stepping_ = false;
    finished_.push_back(then ? std::move(then) : Then([] {}));
    finishedOne_.notify_all();
  }
  serving_ = false;
}

void OffLoopLane::drain() {
  std::vector<Then> done;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done.swap(finished_);
  }
  for (Then& then : done) then();
}

std::size_t OffLoopLane::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return heldLocked();
}

void OffLoopLane::waitForFinished(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  finishedOne_.wait_for(lock, timeout, [this] { return !finished_.empty(); });
}

void OffLoopLane::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    queue_.clear();
  }
  task_ = ThreadPool::Task();  // waits for the step running (a task not started runs here: empty)
  std::lock_guard<std::mutex> lock(mutex_);
  finished_.clear();
}

}  // namespace slabfarm::master
