// ResultIntake: the master's bounded result intake — one dedicated thread that runs what a
// received slab result needs before the scheduler can book it: the decode and validation
// against the job (JobAssembler::decode) and the write of its spool file with fsync
// (slab_result_file.h), so the socket loop only routes the message (docs/master.md, "The
// socket loop"). A task is a self-contained closure: the loop moves the message's frames into
// it (no copy). Finished tasks come back, in the order they ran, as values the loop drains
// without blocking; the loop then books the result with the scheduler (first valid wins stays
// on the loop: the scheduler is single-threaded).
//
// Why one thread of its own, not the shared ThreadPool: ThreadPool::Task::wait() would run a
// task not yet started on the waiting thread; an fsync blocks its thread for milliseconds, which
// the frame write's channel encoding on the pool should not pay; and one disk takes fsyncs one
// at a time anyway.
//
// Bound and backpressure: at most `capacity` results are held (queued, running, or finished and
// not taken). While the intake is full the loop stops reading its socket (full(),
// waitForFinished()): the messages wait in ZeroMQ's queue, whose high-water mark pushes back on the
// peers. The loop also holds back a worker's work requests while one of its results is here,
// so a worker (max_slabs_in_flight 1) has at most one result at the intake.
//
// Ownership: owns the intake thread and the queued closures (and the frames they hold).
// Thread contract: every member from one thread (the socket loop's); the closures run on the
// intake thread. The destructor does what stop() does.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace slabfarm::master {

template <class Done>
class ResultIntake {
 public:
  explicit ResultIntake(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}
  ~ResultIntake() { stop(); }
  ResultIntake(const ResultIntake&) = delete;
  ResultIntake& operator=(const ResultIntake&) = delete;

  std::size_t capacity() const { return capacity_; }
  // Queues a task behind the others (the thread starts on the first); false, and the task is
  // not taken, when the intake is full or stopped.
  bool submit(std::function<Done()>& task) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ || heldLocked() >= capacity_) return false;
    queue_.push_back(std::move(task));
    if (!thread_.joinable()) thread_ = std::thread([this] { serve(); });
    wake_.notify_all();
    return true;
  }
  // The tasks finished since the last call, in the order they ran; never blocks.
  std::vector<Done> takeFinished() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Done> out;
    out.swap(finished_);
    return out;
  }
  // Results held: queued, running, finished but not taken.
  std::size_t pending() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return heldLocked();
  }
  bool full() const { return pending() >= capacity_; }
  // Waits up to `timeout` until a finished task can be taken (the only way a full intake gets
  // room: finished ones count until taken).
  void waitForFinished(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    finishedOne_.wait_for(lock, timeout, [this] { return !finished_.empty(); });
  }
  // Waits for the task in flight, drops the queued ones not started (their frames are freed);
  // the finished stay for takeFinished(). No submit() after.
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
      queue_.clear();
      wake_.notify_all();
    }
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::size_t heldLocked() const { return queue_.size() + (running_ ? 1 : 0) + finished_.size(); }
  void serve() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left to start
      std::function<Done()> task = std::move(queue_.front());
      queue_.pop_front();
      running_ = true;
      lock.unlock();
      Done done = task();
      task = nullptr;  // the message's frames go before the next task
      lock.lock();
      running_ = false;
      finished_.push_back(std::move(done));
      finishedOne_.notify_all();
    }
  }

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, finishedOne_;
  std::deque<std::function<Done()>> queue_;
  std::vector<Done> finished_;
  bool running_ = false;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace slabfarm::master
