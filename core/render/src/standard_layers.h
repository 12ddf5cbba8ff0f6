// Standard layers: how a sub-pixel's passes fill the LCONTENT_* contents the host computes, and
// how their sub-pixels become pixels (docs/rendering.md, "Passes and layers"). The layers
// themselves are created by shaders: the bundled `standard` shader (shaders/standard.c) makes
// the ones a job's `layers` setting names.
//
// Fill rules, for the passes p inside the layer's layerTransRange:
//   diffuse                         the first surface's colour (a base the lights multiply)
//   lights, luminance, specular, ambient, reflection, refl_bm, refraction, fog
//                                   sum of w_p * property_p
//   transparency                    sum over p >= 2 of w_p * shade_p (what later passes add)
//   shade colour                    sum of w_p * shade_p (the final colour)
//   coverage, group ID, UV, motion, pixel mask
//                                   the first surface inside the range (coverage 1, else 0)
// Standard colour layers use passes {1, 1}, transparency {2, 0}, shade colour and data {0, 0},
// so that diffuse * lights + the other colour layers + transparency = shade colour exactly.
// Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <span>

#include "slabfarm/layer_registry.h"
#include "slabfarm/math.h"
#include "slabfarm/status.h"
#include "subpixel_tracer.h"

namespace slabfarm {

// What the passes of one sub-pixel inside one pass range give every standard content (the fill
// rules above), or the sum of that over several sub-pixels. Computed once per distinct range,
// then read by every layer with that range.
struct RangeContents {
  float hits = 0;  // sub-pixels with a surface inside the range
  Vec3 diffuse{0, 0, 0}, lights{0, 0, 0}, luminance{0, 0, 0}, specular{0, 0, 0}, ambient{0, 0, 0};
  Vec3 reflection{0, 0, 0}, reflBm{0, 0, 0}, refraction{0, 0, 0}, fog{0, 0, 0};
  Vec3 transparency{0, 0, 0}, shade{0, 0, 0};
  Vec2 uv{0, 0};
  float uvNatural = 0;
  Vec2 motion{0, 0};
  uint32_t groupId = 0;  // of one sub-pixel's first surface; not summed
  RangeContents& operator+=(const RangeContents& o);
};
RangeContents rangeContents(std::span<const PassShade> passes, int32_t passFirst, int32_t passLast);
// `c` standing for `lanes` sub-pixels that share it: every sum times lanes (groupId kept).
RangeContents scaledContents(const RangeContents& c, float lanes);

// The a, r, g, b element of a float standard layer from contents summed over `count`
// sub-pixels (count 1: one sub-pixel's element, exactly the layer's default where nothing was
// hit). Not for the pixel mask (a bit set, see pixelMaskElement).
void standardLayerArgb(LayerContent content, const RangeContents& contents, float count, float argb[4]);
// The pixel-mask element: the sub-pixel's facet mask where a surface is in range, else 0.
inline uint64_t pixelMaskElement(const RangeContents& contents, uint64_t facetMask) {
  return contents.hits > 0 ? facetMask : 0;
}

// How a standard layer's sub-pixels become pixels.
enum class LayerResolve {
  kFilter,    // the job's pixel filter (colour)
  kBox,       // the pixel's own sub-pixels averaged (coverage, UV, motion)
  kMajority,  // the value most of the pixel's sub-pixels hold (group ID)
  kMaskShare, // the largest facet's share of the pixel (pixel mask)
};
LayerResolve standardLayerResolve(LayerContent content);

}  // namespace slabfarm
