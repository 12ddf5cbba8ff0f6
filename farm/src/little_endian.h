// Little-endian integers written into and read off byte strings: the scene bundle's archive
// (scene_bundle.cpp) and its manifest (bundle_manifest.cpp) share the encoding.
// Ownership: LittleEndianCursor borrows the bytes it reads. Thread contract: one thread.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace slabfarm {

// Little-endian integers into bytes already sized (growing a vector byte by byte makes GCC 12
// report false -Wstringop-overflow warnings at -O3).
inline void putU32(uint8_t* at, uint32_t v) {
  for (int i = 0; i < 4; ++i) at[i] = uint8_t(v >> (8 * i));
}
inline void putU64(uint8_t* at, uint64_t v) {
  for (int i = 0; i < 8; ++i) at[i] = uint8_t(v >> (8 * i));
}

// Reads little-endian integers off bytes; has() is the caller's check before each read.
class LittleEndianCursor {
 public:
  explicit LittleEndianCursor(std::span<const uint8_t> bytes) : bytes_(bytes) {}
  bool has(uint64_t n) const { return n <= bytes_.size() - pos_; }
  uint64_t pos() const { return pos_; }
  uint64_t left() const { return bytes_.size() - pos_; }
  uint32_t u32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(bytes_[pos_ + size_t(i)]) << (8 * i);
    pos_ += 4;
    return v;
  }
  uint64_t u64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= uint64_t(bytes_[pos_ + size_t(i)]) << (8 * i);
    pos_ += 8;
    return v;
  }
  std::string text(size_t n) {
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  void copy(uint8_t* out, size_t n) {
    for (size_t i = 0; i < n; ++i) out[i] = bytes_[pos_ + i];
    pos_ += n;
  }
  void skip(uint64_t n) { pos_ += n; }

 private:
  std::span<const uint8_t> bytes_;
  uint64_t pos_ = 0;
};

}  // namespace slabfarm
