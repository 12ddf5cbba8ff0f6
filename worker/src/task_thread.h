// TaskThread: the worker's one background task at a time (a bundle put + a slab's render, or
// the Cleanup of cancelled jobs), off the socket loop's thread so that heartbeats and cancels
// keep flowing; the loop starts a task and polls done(). TaskOutcome is what a task hands back.
//
// Ownership: the thread owns its task and the outcome until join() hands it out; the
// destructor joins. Thread contract: start, busy, done and join on the loop's thread only; the
// task runs on the thread, and the outcome is published to the loop by done()'s acquire.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "slabfarm/proto/wire_codec.h"

namespace slabfarm::worker {

struct TaskOutcome {
  bool slab = false;                          // a slab task (else: finishing jobs)
  std::optional<proto::WireMessage> message;  // the result to send; none when cancelled
  bool refetch = false;                       // the cached bundle was damaged (and removed)
  std::vector<std::string> log;               // printed by the loop: it alone logs
};

class TaskThread {
 public:
  ~TaskThread() { (void)join(); }
  bool busy() const { return thread_.joinable(); }
  bool done() const { return busy() && done_.load(std::memory_order_acquire); }
  // REQUIRES: !busy().
  void start(std::function<TaskOutcome()> work) {
    done_.store(false, std::memory_order_relaxed);
    thread_ = std::thread([this, work = std::move(work)] {
      outcome_ = work();
      done_.store(true, std::memory_order_release);
    });
  }
  // Waits for the task (if any) and hands out its outcome.
  TaskOutcome join() {
    if (thread_.joinable()) thread_.join();
    return std::move(outcome_);
  }

 private:
  std::thread thread_;
  std::atomic<bool> done_{false};
  TaskOutcome outcome_;
};

}  // namespace slabfarm::worker
