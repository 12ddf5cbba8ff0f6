// The sRGB transfer curve (slabfarm/srgb.h).
#include "slabfarm/srgb.h"

#include <cmath>

namespace slabfarm {

float srgbEncode(float linear) {
  if (!(linear > 0.0031308f)) return linear * 12.92f;  // NaN falls here and stays NaN
  return 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

float srgbDecode(float encoded) {
  if (!(encoded > 0.04045f)) return encoded / 12.92f;
  return std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

}  // namespace slabfarm
