// Channel encoding for the PSD writer: reading a channel row by row (RowReader), encoding a
// whole plane channel into PSD rows (encodeChannel), and ChannelEncodeQueue, which encodes
// the plane channels of a document ahead of the writer as tasks of the process's thread pool
// (thread_pool.h) and hands them back in submission order, so the file bytes never depend on
// the thread count.
//
// Ownership: jobs borrow the document's planes (they must outlive the queue); each encoded
// channel is returned by value. Memory: at most `threads` channels are queued or encoded ahead
// (so at most `threads` encode at once). Thread contract: a ChannelEncodeQueue is used by one
// thread; its tasks only read planes and write their own slot.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "slabfarm/psd_document.h"
#include "slabfarm/thread_pool.h"

namespace slabfarm {

// Yields the native samples of one channel row by row (plane or constant input).
class RowReader {
 public:
  RowReader(const ChannelData& data, size_t width, int depth);
  const uint8_t* row(size_t y) const;

 private:
  const ChannelData& data_;
  size_t width_, bps_;
  std::vector<uint8_t> constant_;
};

struct ChannelEncodeJob {
  const ChannelData* channel = nullptr;    // plane or constant
  const ChannelData* matteAlpha = nullptr; // composite colour: matte over white with this alpha
  size_t width = 0, height = 0;
  int depth = 8;
  PsdCompression compression = PsdCompression::kRle;
};

// Every row of the job's channel, encoded as the PSD stores it.
EncodedRows encodeChannel(const ChannelEncodeJob& job);

class ChannelEncodeQueue {
 public:
  // threads <= 1 encodes each job when it is asked for, on the caller's thread.
  ChannelEncodeQueue(std::vector<ChannelEncodeJob> jobs, unsigned threads);
  ~ChannelEncodeQueue();  // waits for the tasks still queued or running
  ChannelEncodeQueue(const ChannelEncodeQueue&) = delete;
  ChannelEncodeQueue& operator=(const ChannelEncodeQueue&) = delete;

  // The job that comes next in submission order; nullptr when all were taken.
  const ChannelEncodeJob* peek() const;
  // Its encoded rows (blocks until they are ready; encodes them here if no helper has begun).
  EncodedRows take();

 private:
  struct Ahead {  // a job handed to the pool; the task writes `rows`, take() reads it after wait()
    EncodedRows rows;
    std::atomic<bool> dropped{false};  // the queue is going away: skip the encoding
    ThreadPool::Task task;
  };
  void launchUpTo(size_t count);

  std::vector<ChannelEncodeJob> jobs_;
  unsigned threads_;
  size_t taken_ = 0, launched_ = 0;
  std::deque<std::unique_ptr<Ahead>> running_;
};

}  // namespace slabfarm
