// PackBits and per-row sample encoding for PSD channels (docs/psd-format.md §4).
#include "slabfarm/psd_row_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace slabfarm {
namespace {

// Big-endian copy of count samples of 2 or 4 bytes each.
void toBigEndian(const void* samples, size_t count, int bytesPerSample, uint8_t* out) {
  if (bytesPerSample == 2) {
    const uint16_t* s = static_cast<const uint16_t*>(samples);
    for (size_t i = 0; i < count; ++i) {
      uint16_t v = __builtin_bswap16(s[i]);
      std::memcpy(out + 2 * i, &v, 2);
    }
  } else {
    const uint32_t* s = static_cast<const uint32_t*>(samples);
    for (size_t i = 0; i < count; ++i) {
      uint32_t v = __builtin_bswap32(s[i]);
      std::memcpy(out + 4 * i, &v, 4);
    }
  }
}

// Bytes from i (at most 128) before the first run of three equal bytes starts at j > i;
// a run of 2 at the very end stays literal. Rendered content is mostly literal, so the
// scan looks at 16 positions per step where SSE2 is there (always on x86-64).
size_t literalLength(const uint8_t* in, size_t i, size_t n) {
  const size_t end = std::min(n, i + 128);
  size_t j = i + 1;
#if defined(__SSE2__)
  // in[j + 2 + 15] must exist for the loads: j + 17 < n.
  while (j + 16 <= end && j + 17 < n) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + j));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + j + 1));
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + j + 2));
    const int mask = _mm_movemask_epi8(_mm_and_si128(_mm_cmpeq_epi8(a, b), _mm_cmpeq_epi8(a, c)));
    if (mask != 0) return j + size_t(__builtin_ctz(unsigned(mask))) - i;
    j += 16;
  }
#endif
  for (; j < end; ++j)
    if (j + 2 < n && in[j] == in[j + 1] && in[j] == in[j + 2]) break;
  return j - i;
}

}  // namespace

size_t packBits(const uint8_t* in, size_t n, std::vector<uint8_t>& out) {
  const size_t start = out.size();
  out.resize(start + packBitsWorstCase(n));
  uint8_t* o = out.data() + start;
  size_t i = 0;
  while (i < n) {
    // A run of at least 2 equal bytes becomes a repeat packet (2..128 copies).
    size_t run = 1;
    while (i + run < n && run < 128 && in[i + run] == in[i]) ++run;
    if (run >= 2) {
      *o++ = uint8_t(257 - run);
      *o++ = in[i];
      i += run;
      continue;
    }
    // Literals up to 128 bytes, ending where a run of 3 starts: a run of 2 inside literals
    // costs as much as breaking for it, so it stays literal.
    const size_t lit = literalLength(in, i, n);
    *o++ = uint8_t(lit - 1);
    std::memcpy(o, in + i, lit);
    o += lit;
    i += lit;
  }
  out.resize(size_t(o - out.data()));
  return out.size() - start;
}

bool unpackBits(const uint8_t* in, size_t inSize, uint8_t* out, size_t outSize) {
  size_t i = 0, o = 0;
  while (o < outSize) {
    if (i >= inSize) return false;
    uint8_t h = in[i++];
    if (h < 128) {
      size_t lit = size_t(h) + 1;
      if (i + lit > inSize || o + lit > outSize) return false;
      std::memcpy(out + o, in + i, lit);
      i += lit;
      o += lit;
    } else if (h > 128) {
      size_t run = 257 - size_t(h);
      if (i >= inSize || o + run > outSize) return false;
      std::memset(out + o, in[i++], run);
      o += run;
    }  // 128: no-op
  }
  return true;
}

int psdBytesPerSample(int depth) { return depth == 32 ? 4 : depth == 16 ? 2 : 1; }

uint8_t quantize8(float value) {
  if (!(value > 0.0f)) return 0;  // negative and NaN
  if (value >= 1.0f) return 255;
  return uint8_t(value * 255.0f + 0.5f);
}

uint16_t quantize16(float value) {
  if (!(value > 0.0f)) return 0;
  if (value >= 1.0f) return 65535;
  return uint16_t(value * 65535.0f + 0.5f);
}

float quantize32(float value) { return std::isnan(value) ? 0.0f : value; }

PsdCompression psdRowCompression(int64_t rowSamples, int depth, bool psb, bool oiio24Safe) {
  const uint64_t rowBytes = uint64_t(rowSamples) * uint64_t(psdBytesPerSample(depth));
  if (oiio24Safe && packBitsWorstCase(rowBytes) > 65535) return PsdCompression::kRaw;
  if (!psb && packBitsWorstCase(rowBytes) > 65535) return PsdCompression::kRaw;
  return PsdCompression::kRle;
}

void encodePsdRow(const void* samples, size_t count, int depth, PsdCompression compression,
                  EncodedRows& rows) {
  const int bps = psdBytesPerSample(depth);
  const size_t rowBytes = count * size_t(bps);
  const uint8_t* be = static_cast<const uint8_t*>(samples);
  thread_local std::vector<uint8_t> scratch;
  if (bps > 1) {
    scratch.resize(rowBytes);
    toBigEndian(samples, count, bps, scratch.data());
    be = scratch.data();
  }
  if (compression == PsdCompression::kRle) {
    rows.rowLengths.push_back(uint32_t(packBits(be, rowBytes, rows.bytes)));
  } else {
    rows.bytes.insert(rows.bytes.end(), be, be + rowBytes);
    rows.rowLengths.push_back(uint32_t(rowBytes));
  }
}

bool decodePsdRow(const uint8_t* bytes, size_t length, size_t count, int depth,
                  PsdCompression compression, void* samples) {
  const int bps = psdBytesPerSample(depth);
  const size_t rowBytes = count * size_t(bps);
  uint8_t* out = static_cast<uint8_t*>(samples);
  if (compression == PsdCompression::kRle) {
    if (!unpackBits(bytes, length, out, rowBytes)) return false;
  } else {
    if (length != rowBytes) return false;
    std::memcpy(out, bytes, rowBytes);
  }
  // Big-endian in the file: swapping in place is its own inverse (toBigEndian's reverse).
  if (bps == 2) {
    for (size_t i = 0; i < count; ++i) {
      uint16_t v;
      std::memcpy(&v, out + 2 * i, 2);
      v = __builtin_bswap16(v);
      std::memcpy(out + 2 * i, &v, 2);
    }
  } else if (bps == 4) {
    for (size_t i = 0; i < count; ++i) {
      uint32_t v;
      std::memcpy(&v, out + 4 * i, 4);
      v = __builtin_bswap32(v);
      std::memcpy(out + 4 * i, &v, 4);
    }
  }
  return true;
}

void matteRowOverWhite(void* colour, const void* alpha, size_t count, int depth) {
  if (depth == 8) {
    uint8_t* c = static_cast<uint8_t*>(colour);
    const uint8_t* a = static_cast<const uint8_t*>(alpha);
    for (size_t i = 0; i < count; ++i)
      c[i] = uint8_t((uint32_t(c[i]) * a[i] + 255u * (255u - a[i]) + 127u) / 255u);
  } else if (depth == 16) {
    uint16_t* c = static_cast<uint16_t*>(colour);
    const uint16_t* a = static_cast<const uint16_t*>(alpha);
    for (size_t i = 0; i < count; ++i)
      c[i] = uint16_t((uint64_t(c[i]) * a[i] + 65535ull * (65535u - a[i]) + 32767u) / 65535u);
  } else {
    float* c = static_cast<float*>(colour);
    const float* a = static_cast<const float*>(alpha);
    for (size_t i = 0; i < count; ++i) c[i] = c[i] * a[i] + (1.0f - a[i]);
  }
}

}  // namespace slabfarm
