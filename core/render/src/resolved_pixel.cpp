// Resolved pixels: stored form, majority vote, straight alpha, own-sub-pixel rules (see
// resolved_pixel.h).
#include "resolved_pixel.h"

#include <algorithm>
#include <bit>
#include <cstring>

namespace slabfarm {
namespace {

// -0 turned into +0, so that "never written" and "written as zeros" give the same bytes.
inline float canonical(float v) { return v + 0.0f; }

}  // namespace

void storeResolvedPixel(const float argb[4], bool opaque, float* rgba) {
  rgba[0] = canonical(argb[1]);
  rgba[1] = canonical(argb[2]);
  rgba[2] = canonical(argb[3]);
  rgba[3] = opaque ? 1.0f : canonical(argb[0]);
}

float majority(const float* ids, uint32_t n) {
  bool uniform = true;
  for (uint32_t i = 1; i < n && uniform; ++i) uniform = ids[i] == ids[0];
  if (uniform) return ids[0];
  float best = ids[0];
  uint32_t bestCount = 0;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t c = 0;
    for (uint32_t j = 0; j < n; ++j) c += ids[j] == ids[i];
    if (c > bestCount) {
      bestCount = c;
      best = ids[i];
    }
  }
  return best;
}

bool opaqueLayer(LayerResolve rule, LayerContent content) {
  if (content == LayerContent::kCustom) return false;  // a shader's own layer: its alpha is its own
  return rule == LayerResolve::kFilter || rule == LayerResolve::kMaskShare ||
         content == LayerContent::kCoverage || content == LayerContent::kMotionBlur;
}

void unpremultiply(float argb[4]) {
  for (int c = 1; c < 4; ++c) argb[c] = argb[0] > 0 ? argb[c] / argb[0] : 0.0f;
}

void resolveOwnSubpixels(LayerResolve rule, const float* floats, const SlabLayerStorage& storage, size_t li,
                         uint32_t S, uint32_t px, uint32_t py, float argb[4]) {
  const uint32_t n = S * S;
  const uint32_t subW = storage.width();
  auto at = [&](uint32_t i) {
    const int64_t sy = int64_t(py) * S + i / S;
    return floats + (size_t(sy - storage.firstRow()) * subW + px * S + i % S) * 4;
  };
  argb[0] = argb[1] = argb[2] = argb[3] = 0;
  switch (rule) {
    case LayerResolve::kFilter:
    case LayerResolve::kBox:
      for (uint32_t i = 0; i < n; ++i)
        for (int c = 0; c < 4; ++c) argb[c] += at(i)[c];
      for (int c = 0; c < 4; ++c) argb[c] /= float(n);
      return;
    case LayerResolve::kMajority: {
      float ids[64] = {};
      for (uint32_t i = 0; i < n; ++i) ids[i] = at(i)[1];
      const float id = majority(ids, n);
      argb[0] = id > 0 ? 1.0f : 0.0f;
      argb[1] = id;
      return;
    }
    case LayerResolve::kMaskShare: {
      int most = 0;
      for (uint32_t i = 0; i < n; ++i) {
        uint64_t bits;
        std::memcpy(&bits, storage.element(li, px * S + i % S, int64_t(py) * S + i / S), 8);
        most = std::max(most, std::popcount(bits));
      }
      argb[0] = 1;
      argb[1] = argb[2] = argb[3] = float(most) / float(n);
      return;
    }
  }
}

}  // namespace slabfarm
