// srgbQuantize8's table (see srgb_quantize8.h).
#include "slabfarm/srgb_quantize8.h"

#include <bit>
#include <cstring>
#include <vector>

#include "slabfarm/psd_row_codec.h"
#include "slabfarm/srgb.h"

namespace slabfarm {
namespace {

uint8_t exact(float linear) { return quantize8(srgbEncode(linear)); }

constexpr int kBucketShift = 15;                     // buckets of 2^15 consecutive floats
constexpr uint32_t kOne = 0x3f800000u;               // 1.0f: from here on every sample is 255
constexpr uint32_t kBuckets = (kOne >> kBucketShift) + 1;
constexpr uint8_t kAmbiguous = 0;                    // in `more`: the bucket needs exact()

struct Table {
  uint32_t threshold[256];  // [k]: bit pattern of the smallest positive float giving k (k >= 1)
  uint8_t first[kBuckets];  // the sample at the bucket's first float
  uint8_t more[kBuckets];   // 1: no threshold inside; 2: one (compare with threshold[first+1])

  Table() {
    threshold[0] = 0;
    for (int k = 1; k < 256; ++k) {
      uint32_t lo = 1, hi = kOne;  // exact(bits(hi)) == 255 >= k; find the smallest such bits
      while (lo < hi) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (exact(std::bit_cast<float>(mid)) >= k) hi = mid;
        else lo = mid + 1;
      }
      threshold[k] = lo;
    }
    for (uint32_t b = 0; b < kBuckets; ++b) {
      const uint32_t begin = b << kBucketShift, end = begin + (1u << kBucketShift);  // [begin, end)
      const uint8_t s = exact(std::bit_cast<float>(begin));
      first[b] = s;
      int inside = 0;
      for (int k = s + 1; k < 256 && threshold[k] < end; ++k) ++inside;
      more[b] = inside == 0 ? 1 : inside == 1 ? 2 : kAmbiguous;
    }
  }
};

const Table& table() {
  static const Table t;
  return t;
}

}  // namespace

uint8_t srgbQuantize8(float linear) {
  if (!(linear > 0.0f)) return 0;  // negative, zero and NaN
  const uint32_t bits = std::bit_cast<uint32_t>(linear);
  if (bits >= kOne) return 255;  // 1.0 and above, infinity
  const Table& t = table();
  const uint32_t b = bits >> kBucketShift;
  const uint8_t s = t.first[b];
  switch (t.more[b]) {
    case 1: return s;
    case 2: return uint8_t(s + (bits >= t.threshold[s + 1] ? 1 : 0));
    default: return exact(linear);
  }
}

}  // namespace slabfarm
