// ChannelRowReader: one channel of a PsdDocument (constant, plane or encoded rows) read back
// row by row as floats — the stored samples scaled to [0, 1] at 8/16 bits, the floats as stored
// at 32 — for code that needs the document's pixels after they were encoded: the composite's
// blending of layers (docs/psd-profile.md) and the EXR frame writer (docs/exr-output.md).
// Encoded blocks whose bytes are in a source (a spool file) are read one block at a time.
// Ownership: borrows the ChannelData; it must outlive the reader. Thread contract: one thread
// per reader; several readers may read the same channel at once.
#pragma once

#include <cstdint>
#include <vector>

#include "slabfarm/psd_document.h"
#include "slabfarm/status.h"

namespace slabfarm {

class ChannelRowReader {
 public:
  // Rows of `width` samples of `depth` (8, 16 or 32) bits.
  ChannelRowReader(const ChannelData& data, uint32_t width, int depth);

  // The next row into out[0..width). Encoded rows that end early or do not decode to exactly
  // one row (decodePsdRow) are kCorrupt, naming the row.
  Status next(float* out);

 private:
  const ChannelData& data_;
  uint32_t width_;
  int depth_;
  uint64_t row_ = 0;
  size_t block_ = 0, blockRow_ = 0, blockOffset_ = 0;
  std::vector<uint8_t> bytes_;     // one row of native samples
  std::vector<uint8_t> streamed_;  // the current block's bytes, when they come from a source
};

}  // namespace slabfarm
