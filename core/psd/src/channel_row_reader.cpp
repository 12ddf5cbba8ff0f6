// ChannelRowReader (slabfarm/channel_row_reader.h).
#include "slabfarm/channel_row_reader.h"

#include <algorithm>
#include <string>

#include "slabfarm/psd_row_codec.h"

namespace slabfarm {
namespace {

// Native samples of a row to floats (8/16 bits scaled to [0, 1]).
void toFloats(const uint8_t* samples, uint32_t count, int depth, float* out) {
  for (uint32_t i = 0; i < count; ++i) {
    if (depth == 8) out[i] = float(samples[i]) / 255.0f;
    else if (depth == 16) out[i] = float(reinterpret_cast<const uint16_t*>(samples)[i]) / 65535.0f;
    else out[i] = reinterpret_cast<const float*>(samples)[i];
  }
}

}  // namespace

ChannelRowReader::ChannelRowReader(const ChannelData& data, uint32_t width, int depth)
    : data_(data), width_(width), depth_(depth) {}

Status ChannelRowReader::next(float* out) {
  const uint64_t row = row_++;
  switch (data_.kind()) {
    case ChannelData::Kind::kConstant:
      std::fill(out, out + width_, data_.constantValue());
      return Status::ok();
    case ChannelData::Kind::kPlane: {
      const size_t stride = data_.planeStride() != 0 ? data_.planeStride() : width_;
      const auto* base = static_cast<const uint8_t*>(data_.planeSamples());
      toFloats(base + row * stride * size_t(psdBytesPerSample(depth_)), width_, depth_, out);
      return Status::ok();
    }
    case ChannelData::Kind::kEncoded: break;
  }
  const auto& blocks = data_.encodedBlocks();
  while (block_ < blocks.size() && blockRow_ >= blocks[block_].rowLengths.size()) {
    ++block_;
    blockRow_ = blockOffset_ = 0;
  }
  const std::string where = "encoded channel row " + std::to_string(row);
  if (block_ >= blocks.size()) return Status::corrupt(where + ": past the last encoded row");
  const EncodedRows& b = blocks[block_];
  // A streamed block is read whole when its first row is: one read per slab and channel.
  if (b.source && blockRow_ == 0) {
    streamed_.resize(size_t(b.byteCount()));
    if (Status st = b.readBytes(0, streamed_.data(), streamed_.size()); !st.isOk()) return st;
  }
  const uint8_t* blockBytes = b.source ? streamed_.data() : b.bytes.data();
  const size_t length = b.rowLengths[blockRow_++];
  if (blockOffset_ + length > b.byteCount()) return Status::corrupt(where + ": its bytes end early");
  const uint8_t* in = blockBytes + blockOffset_;
  blockOffset_ += length;
  bytes_.resize(size_t(width_) * size_t(psdBytesPerSample(depth_)));
  if (!decodePsdRow(in, length, width_, depth_, b.compression, bytes_.data()))
    return Status::corrupt(where + ": its " + std::to_string(length) + " bytes do not decode to one row");
  toFloats(bytes_.data(), width_, depth_, out);
  return Status::ok();
}

}  // namespace slabfarm
