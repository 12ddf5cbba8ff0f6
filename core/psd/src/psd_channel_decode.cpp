// Channel payload codecs of the PSD format (docs/psd-format.md §4): raw, PackBits RLE with
// per-row counts, ZIP and ZIP with prediction; big-endian samples to native.
#include "psd_channel_decode.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

#include "slabfarm/machine_memory.h"
#include "slabfarm/psd_row_codec.h"

namespace slabfarm {
namespace {

constexpr uint64_t kMaxPackBitsRatio = 128;  // one header byte + one byte -> 128 bytes
constexpr uint64_t kMaxZlibRatio = 1100;     // deflate's limit is about 1032:1

// rows x rowBytes, or false when it does not fit in 64 bits.
bool planeBytes(uint64_t width, uint64_t rows, int depth, uint64_t* total) {
  uint64_t rowBytes = psdRowBytes(width, depth);
  if (rowBytes != 0 && rows > std::numeric_limits<uint64_t>::max() / rowBytes) return false;
  *total = rowBytes * rows;
  return true;
}

// Inflates the whole window into out[0..size). The stream must yield at least size bytes
// and then end: a stream cut short after its last pixel byte (only the Adler-32 missing) is
// still a truncated file. Bytes past size are inflated into a small scratch and dropped, so
// work stays bounded by the input (deflate expands at most ~1032:1).
bool inflateInto(PsdByteCursor& data, uint8_t* out, uint64_t size) {
  uint64_t start = data.offset();
  std::span<const uint8_t> in = data.bytes(data.remaining(), "ZIP data");
  if (!data.ok()) return false;
  z_stream zs{};
  if (inflateInit(&zs) != Z_OK) return data.failAt(start, "zlib initialisation failed");
  constexpr uint64_t kChunk = uint64_t(1) << 30;  // avail_in/avail_out are 32-bit
  uint8_t discard[256];
  uint64_t inUsed = 0, outUsed = 0, extra = 0;
  int rc = Z_OK;
  while (rc == Z_OK) {
    if (zs.avail_in == 0 && inUsed < in.size()) {
      uint64_t n = std::min<uint64_t>(kChunk, in.size() - inUsed);
      zs.next_in = const_cast<Bytef*>(in.data() + inUsed);
      zs.avail_in = uInt(n);
      inUsed += n;
    }
    bool spill = outUsed == size;
    uint64_t n = spill ? sizeof(discard) : std::min<uint64_t>(kChunk, size - outUsed);
    zs.next_out = spill ? discard : out + outUsed;
    zs.avail_out = uInt(n);
    rc = inflate(&zs, Z_NO_FLUSH);
    (spill ? extra : outUsed) += n - zs.avail_out;
    if (rc == Z_BUF_ERROR && zs.avail_in == 0 && inUsed == in.size()) break;  // input ran out
    if (rc == Z_BUF_ERROR) rc = Z_OK;
  }
  uint64_t consumed = uint64_t(zs.total_in);
  std::string message = zs.msg ? zs.msg : "";
  inflateEnd(&zs);
  if (rc == Z_STREAM_END && outUsed == size) return true;
  if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR) {
    return data.failAt(start + consumed, "ZIP data is corrupt (" + message + ")");
  }
  if (rc == Z_STREAM_END) {
    return data.failAt(start + consumed, "ZIP stream ends after " + std::to_string(outUsed) +
                                             " of " + std::to_string(size) + " bytes");
  }
  return data.failAt(start + consumed, "ZIP data is cut off after " +
                                           std::to_string(outUsed + extra) + " of " +
                                           std::to_string(size) + " bytes");
}

// Undoes the per-row delta coding of ZIP-with-prediction (psd.md §4), in place.
void undoPrediction(uint8_t* buf, uint64_t width, uint64_t rows, int depth) {
  if (depth == 8) {
    for (uint64_t r = 0; r < rows; ++r) {
      uint8_t* row = buf + r * width;
      for (uint64_t x = 1; x < width; ++x) row[x] = uint8_t(row[x] + row[x - 1]);
    }
  } else if (depth == 16) {
    for (uint64_t r = 0; r < rows; ++r) {
      uint8_t* row = buf + r * width * 2;
      uint16_t prev = uint16_t((row[0] << 8) | row[1]);
      for (uint64_t x = 1; x < width; ++x) {
        prev = uint16_t(prev + ((row[2 * x] << 8) | row[2 * x + 1]));
        row[2 * x] = uint8_t(prev >> 8);
        row[2 * x + 1] = uint8_t(prev);
      }
    }
  } else {  // 32: byte deltas over the row, then the four byte planes back into floats
    std::vector<uint8_t> planes(size_t(width * 4));
    for (uint64_t r = 0; r < rows; ++r) {
      uint8_t* row = buf + r * width * 4;
      for (uint64_t i = 1; i < width * 4; ++i) row[i] = uint8_t(row[i] + row[i - 1]);
      std::memcpy(planes.data(), row, planes.size());
      for (uint64_t x = 0; x < width; ++x)
        for (uint64_t b = 0; b < 4; ++b) row[x * 4 + b] = planes[size_t(b * width + x)];
    }
  }
}

}  // namespace

uint64_t psdRowBytes(uint64_t width, int depth) {
  return depth == 1 ? (width + 7) / 8 : width * uint64_t(depth / 8);
}

bool readPsdRleCounts(PsdByteCursor& cursor, uint64_t rows, uint64_t rowBytes, bool psb,
                      std::vector<uint64_t>* counts, uint64_t* total) {
  uint64_t countBytes = psb ? 4 : 2;
  if (rows > cursor.remaining() / countBytes) {
    return cursor.fail("RLE needs " + std::to_string(rows) + " row counts, only " +
                       std::to_string(cursor.remaining()) + " bytes left");
  }
  if (counts) counts->resize(size_t(rows));
  *total = 0;
  for (uint64_t r = 0; r < rows; ++r) {
    uint64_t at = cursor.offset();
    uint64_t n = psb ? cursor.u32("RLE row count") : cursor.u16("RLE row count");
    if (n * kMaxPackBitsRatio < rowBytes) {
      return cursor.failAt(at, "RLE row " + std::to_string(r) + ": " + std::to_string(n) +
                                   " packed bytes cannot hold a row of " +
                                   std::to_string(rowBytes));
    }
    if (counts) (*counts)[size_t(r)] = n;
    *total += n;
  }
  return cursor.ok();
}

bool unpackPsdRleRows(PsdByteCursor& cursor, const uint64_t* counts, uint64_t rows,
                      uint64_t rowBytes, uint8_t* out) {
  for (uint64_t r = 0; r < rows && cursor.ok(); ++r) {
    uint64_t at = cursor.offset();
    std::span<const uint8_t> packed = cursor.bytes(counts[r], "RLE row");
    if (cursor.ok() &&
        !unpackBits(packed.data(), packed.size(), out + r * rowBytes, size_t(rowBytes))) {
      return cursor.failAt(at, "RLE row " + std::to_string(r) + " does not unpack to " +
                                   std::to_string(rowBytes) + " bytes");
    }
  }
  return cursor.ok();
}

bool checkPsdChannelPayload(PsdByteCursor payload, uint16_t compression, uint64_t width,
                            uint64_t height, int depth, bool psb) {
  uint64_t total = 0;
  if (!planeBytes(width, height, depth, &total)) {
    return payload.fail("plane " + std::to_string(width) + " x " + std::to_string(height) +
                        " is too large");
  }
  uint64_t left = payload.remaining();
  switch (compression) {
    case kPsdRaw:
      if (left < total) {
        return payload.fail("raw data of " + std::to_string(left) + " bytes is shorter than the " +
                            std::to_string(width) + " x " + std::to_string(height) + " plane (" +
                            std::to_string(total) + " bytes)");
      }
      return true;
    case kPsdRle: {
      uint64_t packed = 0;
      if (!readPsdRleCounts(payload, height, psdRowBytes(width, depth), psb, nullptr, &packed))
        return false;
      if (packed > payload.remaining()) {
        return payload.fail("RLE rows add up to " + std::to_string(packed) + " bytes, " +
                            std::to_string(payload.remaining()) + " left");
      }
      return true;
    }
    case kPsdZip:
    case kPsdZipPrediction:
      if (compression == kPsdZipPrediction && depth == 1)
        return payload.fail("ZIP with prediction is undefined at depth 1");
      if (total / kMaxZlibRatio > left + 1) {
        return payload.fail("ZIP data of " + std::to_string(left) + " bytes cannot hold a " +
                            std::to_string(width) + " x " + std::to_string(height) + " plane");
      }
      return true;
    default:
      return payload.fail("compression " + std::to_string(compression) + " is not 0..3");
  }
}

uint8_t* preparePsdPlane(PsdPlane& plane, int depth, std::vector<uint8_t>& scratch) {
  size_t count = plane.width() * plane.height();
  plane.depth = depth == 1 ? 8 : depth;
  switch (depth) {
    case 1:
      plane.u8.resize(count);
      scratch.resize(size_t(psdRowBytes(plane.width(), 1) * plane.height()));
      return scratch.data();
    case 8:
      plane.u8.resize(count);
      return plane.u8.data();
    case 16:
      plane.u16.resize(count);
      return reinterpret_cast<uint8_t*>(plane.u16.data());  // bytes first, swapped in place
    default:
      plane.f32.resize(count);
      return reinterpret_cast<uint8_t*>(plane.f32.data());
  }
}

void finishPsdPlane(PsdPlane& plane, int depth, const std::vector<uint8_t>& scratch) {
  size_t width = plane.width(), count = width * plane.height();
  if (depth == 1) {
    size_t rowBytes = (width + 7) / 8;
    for (size_t y = 0; y < plane.height(); ++y) {
      const uint8_t* row = scratch.data() + y * rowBytes;
      for (size_t x = 0; x < width; ++x) {
        bool black = (row[x >> 3] >> (7 - (x & 7))) & 1;  // bitmap mode: 1 = black
        plane.u8[y * width + x] = black ? 0 : 255;
      }
    }
  } else if (depth == 16) {
    auto* bytes = reinterpret_cast<uint8_t*>(plane.u16.data());
    for (size_t i = 0; i < count; ++i) {
      plane.u16[i] = uint16_t((bytes[2 * i] << 8) | bytes[2 * i + 1]);
    }
  } else if (depth == 32) {
    auto* bytes = reinterpret_cast<uint8_t*>(plane.f32.data());
    for (size_t i = 0; i < count; ++i) {
      const uint8_t* b = bytes + 4 * i;
      uint32_t v = (uint32_t(b[0]) << 24) | (uint32_t(b[1]) << 16) | (uint32_t(b[2]) << 8) | b[3];
      plane.f32[i] = std::bit_cast<float>(v);
    }
  }
}

bool checkPsdPlaneMemory(PsdByteCursor& cursor, uint64_t width, uint64_t height, int depth, uint64_t planes) {
  static const uint64_t kMaxDecodedBytes = machineMemoryBytes() / 2;
  const uint64_t sampleBytes = std::max(1, depth / 8);  // depth 1 unpacks to a byte a pixel
  const uint64_t decodedPlane = width * height * sampleBytes;  // sides of at most 300000 (the header's check)
  if (decodedPlane == 0 || planes <= kMaxDecodedBytes / decodedPlane) return true;
  return cursor.fail(std::to_string(planes) + " plane(s) of " + std::to_string(width) + " x " + std::to_string(height) +
                     " at depth " + std::to_string(depth) + " exceed half of this machine's memory (" +
                     byteCountText(kMaxDecodedBytes) + ") decoded");
}

bool decodePsdChannelPayload(PsdByteCursor payload, uint16_t compression, int depth, bool psb,
                             PsdPlane& plane) {
  uint64_t width = plane.width(), height = plane.height();
  if (!checkPsdChannelPayload(payload, compression, width, height, depth, psb)) return false;
  if (!checkPsdPlaneMemory(payload, width, height, depth, 1)) return false;
  uint64_t rowBytes = psdRowBytes(width, depth);
  std::vector<uint8_t> scratch;
  uint8_t* out = preparePsdPlane(plane, depth, scratch);
  switch (compression) {
    case kPsdRaw: {
      std::span<const uint8_t> raw = payload.bytes(rowBytes * height, "raw data");
      if (!payload.ok()) return false;
      if (!raw.empty()) std::memcpy(out, raw.data(), raw.size());
      break;
    }
    case kPsdRle: {
      std::vector<uint64_t> counts;
      uint64_t total = 0;
      if (!readPsdRleCounts(payload, height, rowBytes, psb, &counts, &total) ||
          !unpackPsdRleRows(payload, counts.data(), height, rowBytes, out)) {
        return false;
      }
      break;
    }
    default:
      if (!inflateInto(payload, out, rowBytes * height)) return false;
      if (compression == kPsdZipPrediction) undoPrediction(out, width, height, depth);
      break;
  }
  finishPsdPlane(plane, depth, scratch);
  return true;
}

}  // namespace slabfarm
