// Channel encoding for the PSD writer: reading a channel row by row (RowReader), encoding a
// whole plane channel into PSD rows (encodeChannel), and ChannelEncodeQueue, which encodes
// the plane channels of a document ahead of the writer on worker threads and hands them
// back in submission order, so the file bytes never depend on the thread count.
//
// Ownership: jobs borrow the document's planes (they must outlive the queue); each encoded
// channel is returned by value. Memory: at most `threads` encoded channels wait in the queue.
// Thread contract: a ChannelEncodeQueue is used by one thread; its workers only read planes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <future>
#include <vector>

#include "slabfarm/psd_document.h"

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
  ~ChannelEncodeQueue();  // waits for the jobs still running
  ChannelEncodeQueue(const ChannelEncodeQueue&) = delete;
  ChannelEncodeQueue& operator=(const ChannelEncodeQueue&) = delete;

  // The job that comes next in submission order; nullptr when all were taken.
  const ChannelEncodeJob* peek() const;
  // Its encoded rows (blocks until they are ready).
  EncodedRows take();

 private:
  void launchUpTo(size_t count);

  std::vector<ChannelEncodeJob> jobs_;
  unsigned threads_;
  size_t taken_ = 0, launched_ = 0;
  std::deque<std::future<EncodedRows>> running_;
};

}  // namespace slabfarm
