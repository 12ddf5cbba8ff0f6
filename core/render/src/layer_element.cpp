// Layer elements: storage form <-> ARGB_Real (see layer_element.h).
#include "layer_element.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace slabfarm {
namespace {

uint8_t toByte(float v) {
  if (!(v > 0)) return 0;  // also NaN
  return static_cast<uint8_t>(std::lround(std::min(v, 1.0f) * 255.0f));
}

float chunk(uint64_t bits, int index) { return float((bits >> (16 * index)) & 0xFFFFu); }

uint64_t unchunk(float v, int index) {
  const float c = std::clamp(v, 0.0f, 65535.0f);
  return uint64_t(uint32_t(c)) << (16 * index);
}

bool isPixelMask(const RegisteredLayer& layer) {
  return layer.description.content == LayerContent::kPixelMask && layer.elementBytes == 8;
}

}  // namespace

void pixelMaskToArgb(uint64_t bits, float argb[4]) {
  argb[1] = chunk(bits, 0);
  argb[2] = chunk(bits, 1);
  argb[3] = chunk(bits, 2);
  argb[0] = chunk(bits, 3);
}

uint64_t pixelMaskFromArgb(const float argb[4]) {
  return unchunk(argb[1], 0) | unchunk(argb[2], 1) | unchunk(argb[3], 2) | unchunk(argb[0], 3);
}

void elementToArgb(const RegisteredLayer& layer, const uint8_t* e, float argb[4]) {
  switch (layer.description.dataType) {
    case LayerDataType::kArgbReal:
      std::memcpy(argb, e, 16);
      return;
    case LayerDataType::kArgbS8:
      for (int c = 0; c < 4; ++c) argb[c] = float(e[c]) / 255.0f;
      return;
    case LayerDataType::kRgb8:
      argb[0] = 1;
      for (int c = 0; c < 3; ++c) argb[c + 1] = float(e[c]) / 255.0f;
      return;
    case LayerDataType::kCustom:
      if (isPixelMask(layer)) {
        uint64_t bits;
        std::memcpy(&bits, e, 8);
        pixelMaskToArgb(bits, argb);
        return;
      }
      std::memset(argb, 0, 16);
      std::memcpy(argb, e, std::min<size_t>(layer.elementBytes, 16));
      return;
  }
}

void argbToElement(const RegisteredLayer& layer, const float argb[4], uint8_t* e) {
  switch (layer.description.dataType) {
    case LayerDataType::kArgbReal:
      std::memcpy(e, argb, 16);
      return;
    case LayerDataType::kArgbS8:
      for (int c = 0; c < 4; ++c) e[c] = toByte(argb[c]);
      return;
    case LayerDataType::kRgb8:
      for (int c = 0; c < 3; ++c) e[c] = toByte(argb[c + 1]);
      return;
    case LayerDataType::kCustom:
      if (isPixelMask(layer)) {
        const uint64_t bits = pixelMaskFromArgb(argb);
        std::memcpy(e, &bits, 8);
        return;
      }
      std::memcpy(e, argb, std::min<size_t>(layer.elementBytes, 16));
      return;
  }
}

}  // namespace slabfarm
