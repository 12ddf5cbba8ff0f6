// srgbQuantize8 is quantize8(srgbEncode(x)) for every float: checked exhaustively within 2^16
// floats of every threshold (where a table could be off by one), at a stride everywhere else,
// and at the special values.
#include "slabfarm/srgb_quantize8.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "slabfarm/psd_row_codec.h"
#include "slabfarm/srgb.h"

namespace slabfarm {
namespace {

uint8_t exact(float x) { return quantize8(srgbEncode(x)); }

TEST(SrgbQuantize8, EqualsTheExactFunctionAroundEveryThreshold) {
  uint64_t checked = 0, failures = 0;
  uint32_t previous = 0;
  for (uint32_t bits = 1; bits < 0x3f800000u; bits += 1u << 12) {
    const uint8_t s = exact(std::bit_cast<float>(bits));
    if (s != exact(std::bit_cast<float>(previous)) || bits == 1) {
      // A sample boundary lies in (previous, bits]: every float around it.
      const uint32_t lo = previous > (1u << 16) ? previous - (1u << 16) : 1;
      for (uint32_t b = lo; b <= bits + (1u << 16); ++b, ++checked)
        if (srgbQuantize8(std::bit_cast<float>(b)) != exact(std::bit_cast<float>(b)) && ++failures < 5)
          ADD_FAILURE() << "bits " << std::hex << b << ": " << int(srgbQuantize8(std::bit_cast<float>(b)))
                        << " != " << int(exact(std::bit_cast<float>(b)));
    }
    EXPECT_EQ(srgbQuantize8(std::bit_cast<float>(bits)), s) << std::hex << bits;
    previous = bits;
  }
  EXPECT_EQ(failures, 0u);
  EXPECT_GT(checked, 255u * (1u << 17));  // every one of the 255 boundaries was visited
}

TEST(SrgbQuantize8, SpecialValues) {
  const float inf = std::numeric_limits<float>::infinity();
  for (float x : {0.0f, -0.0f, -1.0f, -inf, std::numeric_limits<float>::quiet_NaN(), 1.0f, 1.5f, inf,
                  std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::min(), 0.5f, 0.0031308f,
                  std::nextafter(0.0031308f, 1.0f)})
    EXPECT_EQ(srgbQuantize8(x), exact(x)) << x;
}

}  // namespace
}  // namespace slabfarm
