// parallelFor: runs fn(item, worker) for item in [0, count) on `threads` threads that take items
// in order from a shared counter. Which thread runs which item varies from run to run, so fn
// must write only to places owned by its item (or by its worker index, 0..threads-1).
// Each worker thread gets flush-to-zero/denormals-are-zero (Embree's requirement) before its
// first item. Blocks until every item is done. threads == 0 means one per core.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <thread>
#include <vector>

#include "embree_device.h"

namespace slabfarm {

inline unsigned resolveThreadCount(unsigned threads) {
  if (threads > 0) return threads;
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? n : 1;
}

inline void parallelFor(std::size_t count, unsigned threads,
                        const std::function<void(std::size_t item, unsigned worker)>& fn) {
  threads = resolveThreadCount(threads);
  if (threads > count) threads = static_cast<unsigned>(count > 0 ? count : 1);
  std::atomic<std::size_t> next{0};
  auto work = [&](unsigned worker) {
    enableFlushDenormalsToZero();
    for (std::size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1)) fn(i, worker);
  };
  if (threads <= 1) {
    work(0);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace slabfarm
