// OffLoopLane: the heavy steps of clients' messages, run off the master's socket loop on the
// process's shared ThreadPool, one at a time in arrival order (docs/master.md, "What runs
// where"): a blob's or an archive's chunk written to the spool (and, on the last one, the whole
// file hashed), a manifest offered (hashed, decoded, stored), a submit's check (prepareJob: the
// manifest read, the shaders loaded and hashed, the output folder), an archive packed from
// blobs for an older worker. Each step is a closure that works only on copies and on
// thread-safe views (content_store.h's contract) and returns what the loop does with its
// outcome; the loop runs those continuations, in order, when it drains the lane every turn.
//
// Why one lane in arrival order: a client's messages keep their meaning — a submit that arrives
// while its last blob is being verified is checked after the blob is stored (not refused), and
// two uploads of the same blob interleave as they did on the loop. Why the shared pool: the
// steps are short or rare (the pool's helpers exist anyway); the lane holds at most one helper
// at a time, and the loop never waits on a pool task (ThreadPool::Task::wait() would run it on
// the loop) except at stop().
//
// Bound and backpressure: at most `capacity` steps are held (queued, running, or finished and
// not drained); each holds one message (a chunk is at most 1 MiB). While the lane is full the
// loop reads no message (as with a full result intake): they wait in ZeroMQ's queue.
//
// Ownership: owns the queued closures (and the messages they hold) and the pool task that runs
// them. Thread contract: every member from one thread (the socket loop's); the closures run on
// a pool helper, one at a time. The destructor does what stop() does.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <vector>

#include "slabfarm/thread_pool.h"

namespace slabfarm::master {

class OffLoopLane {
 public:
  using Then = std::function<void()>;   // on the loop, from drain()
  using Step = std::function<Then()>;   // on a pool helper

  explicit OffLoopLane(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}
  ~OffLoopLane() { stop(); }
  OffLoopLane(const OffLoopLane&) = delete;
  OffLoopLane& operator=(const OffLoopLane&) = delete;

  // Queues a step behind the others; false (the step is not taken) when full or stopped.
  bool submit(Step step);
  // Runs the continuations of the steps finished since the last call, in order; never blocks.
  void drain();
  // Steps held: queued, running, finished and not drained.
  std::size_t pending() const;
  bool full() const { return pending() >= capacity_; }
  // Waits up to `timeout` for a step to finish (a full lane gets room only by drain()).
  void waitForFinished(std::chrono::milliseconds timeout);
  // Drops the queued steps, waits for the one running; the finished are dropped too (a submit
  // not answered yet was never journaled: its client's submit fails, as if the master died).
  void stop();

 private:
  void serve();  // on a pool helper: runs queued steps until none is left
  std::size_t heldLocked() const { return queue_.size() + (stepping_ ? 1 : 0) + finished_.size(); }

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable finishedOne_;
  std::deque<Step> queue_;
  std::vector<Then> finished_;
  bool serving_ = false;   // a pool task is (or is about to be) in serve()
  bool stepping_ = false;  // ... and runs a step now
  bool stopping_ = false;
  ThreadPool::Task task_;
};

}  // namespace slabfarm::master
