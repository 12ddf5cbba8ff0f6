// parallelFor for render work: ThreadPool::shared().parallelFor (thread_pool.h: fn(item, worker)
// once per item of [0, count), on at most `threads` threads, 0 = one per core; fn writes only
// to places owned by its item or its worker index 0..threads-1) with flush-to-zero and
// denormals-are-zero set around every item, Embree's requirement of every thread that traces.
// The pool's threads keep their MXCSR between items, so the mode is restored after each item
// and work that is not rendering (the PSD writer's encoding) runs in the thread's own mode.
// Thread contract: as ThreadPool::parallelFor; blocks until every item is done.
#pragma once

#include <cstddef>
#include <functional>

#include "embree_device.h"
#include "slabfarm/thread_pool.h"

namespace slabfarm {

inline void parallelFor(std::size_t count, unsigned threads,
                        const std::function<void(std::size_t item, unsigned worker)>& fn) {
  ThreadPool::shared().parallelFor(count, threads, [&fn](std::size_t item, unsigned worker) {
    const FlushDenormalsToZeroScope denormals;
    fn(item, worker);
  });
}

}  // namespace slabfarm
