// Channel encoding for the PSD writer (see psd_channel_encoder.h).
#include "psd_channel_encoder.h"

#include <algorithm>
#include <cstring>
#include <optional>

#include "slabfarm/psd_row_codec.h"

namespace slabfarm {
namespace {

// One row of `width` samples at `depth`, all equal to `value`, native byte order.
std::vector<uint8_t> constantRow(float value, size_t width, int depth) {
  const int bps = psdBytesPerSample(depth);
  std::vector<uint8_t> row(width * size_t(bps));
  if (depth == 8) {
    std::fill(row.begin(), row.end(), quantize8(value));
  } else if (depth == 16) {
    const uint16_t v = quantize16(value);
    for (size_t i = 0; i < width; ++i) std::memcpy(row.data() + 2 * i, &v, 2);
  } else {
    const float v = quantize32(value);
    for (size_t i = 0; i < width; ++i) std::memcpy(row.data() + 4 * i, &v, 4);
  }
  return row;
}

}  // namespace

RowReader::RowReader(const ChannelData& data, size_t width, int depth)
    : data_(data), width_(width), bps_(size_t(psdBytesPerSample(depth))) {
  if (data.kind() == ChannelData::Kind::kConstant)
    constant_ = constantRow(data.constantValue(), width, depth);
}

const uint8_t* RowReader::row(size_t y) const {
  if (!constant_.empty() || width_ == 0) return constant_.data();
  const size_t stride = data_.planeStride() ? data_.planeStride() : width_;
  return static_cast<const uint8_t*>(data_.planeSamples()) + y * stride * bps_;
}

EncodedRows encodeChannel(const ChannelEncodeJob& job) {
  EncodedRows rows;
  rows.compression = job.compression;
  rows.rowLengths.reserve(job.height);
  const size_t rowBytes = job.width * size_t(psdBytesPerSample(job.depth));
  // Rendered content is mostly literal: about the raw size, plus PackBits' headers.
  rows.bytes.reserve(job.height * (job.compression == PsdCompression::kRle
                                       ? packBitsWorstCase(rowBytes) : rowBytes));
  RowReader colour(*job.channel, job.width, job.depth);
  std::vector<uint8_t> matted;
  std::optional<RowReader> alpha;
  if (job.matteAlpha) {
    alpha.emplace(*job.matteAlpha, job.width, job.depth);
    matted.resize(rowBytes);
  }
  for (size_t y = 0; y < job.height; ++y) {
    const uint8_t* samples = colour.row(y);
    if (alpha) {
      std::memcpy(matted.data(), samples, rowBytes);
      matteRowOverWhite(matted.data(), alpha->row(y), job.width, job.depth);
      samples = matted.data();
    }
    encodePsdRow(samples, job.width, job.depth, job.compression, rows);
  }
  return rows;
}

ChannelEncodeQueue::ChannelEncodeQueue(std::vector<ChannelEncodeJob> jobs, unsigned threads)
    : jobs_(std::move(jobs)), threads_(threads) {
  if (threads_ > 1) launchUpTo(threads_);
}

ChannelEncodeQueue::~ChannelEncodeQueue() {
  // Channels encoded ahead but never taken (the write failed): not worth finishing. Each task
  // handle then waits for a task already running.
  for (auto& ahead : running_) ahead->dropped = true;
}

void ChannelEncodeQueue::launchUpTo(size_t count) {
  while (running_.size() < count && launched_ < jobs_.size()) {
    const ChannelEncodeJob* job = &jobs_[launched_++];
    auto ahead = std::make_unique<Ahead>();
    Ahead* slot = ahead.get();  // stable: the Ahead lives on the heap until taken
    ahead->task = ThreadPool::shared().run([job, slot] {
      if (!slot->dropped) slot->rows = encodeChannel(*job);
    });
    running_.push_back(std::move(ahead));
  }
}

const ChannelEncodeJob* ChannelEncodeQueue::peek() const {
  return taken_ < jobs_.size() ? &jobs_[taken_] : nullptr;
}

EncodedRows ChannelEncodeQueue::take() {
  if (taken_ >= jobs_.size()) return {};
  if (threads_ <= 1) return encodeChannel(jobs_[taken_++]);
  std::unique_ptr<Ahead> ahead = std::move(running_.front());
  running_.pop_front();
  ahead->task.wait();
  EncodedRows rows = std::move(ahead->rows);
  ++taken_;
  launchUpTo(threads_);
  return rows;
}

}  // namespace slabfarm
