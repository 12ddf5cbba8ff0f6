// FirstFailure: the error of a parallel loop whose items may fail — the Status of the failing
// item with the lowest index, so the error a loop reports does not depend on which thread got
// there first. Items after a failure already known may be skipped (skip()): the lowest failing
// item is never skipped, because the failure recorded so far is never below it.
//
// Use: `if (failures.skip(item)) return; ... if (!st.isOk()) return failures.fail(item, st);`,
// then `failures.status()` once the loop has returned.
// Thread contract: skip() and fail() from any number of threads at once; status() after the
// loop (the pool's return orders the items' writes before it).
#pragma once

#include <atomic>
#include <cstddef>
#include <limits>
#include <mutex>

#include "slabfarm/status.h"

namespace slabfarm {

class FirstFailure {
 public:
  // True when an item below `item` has already failed: its result would not be used.
  bool skip(std::size_t item) const { return item > first_.load(std::memory_order_relaxed); }

  void fail(std::size_t item, Status status) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (item >= first_.load(std::memory_order_relaxed)) return;
    first_.store(item, std::memory_order_relaxed);
    status_ = std::move(status);
  }

  bool failed() const { return first_.load(std::memory_order_relaxed) != kNone; }

  // The lowest failing item's Status; OK when none failed.
  Status status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }

 private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::atomic<std::size_t> first_{kNone};
  mutable std::mutex mutex_;
  Status status_;
};

}  // namespace slabfarm
