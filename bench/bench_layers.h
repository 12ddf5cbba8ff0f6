// Benchmark content: deterministic, rendered-looking 8-bit RGBA layers and their composite.
//
// The PSD writer's speed depends on what PackBits sees, so the content imitates renderer
// output rather than being constant or pure noise: smooth colour gradients with per-pixel
// grain (colour rows come out almost all literal runs, as real renders do), alpha opaque over
// most of each layer with a soft-edged silhouette, and zero colour where alpha is zero (the
// long runs a renderer's empty background gives). The same seed gives the same bytes whatever
// the thread count. Planar, because that is what PsdDocument borrows without copying.
#pragma once

#include <cstdint>
#include <vector>

namespace slabfarm::bench {

// One square 8-bit image as four planes of size * size samples, rows top to bottom,
// straight (not premultiplied) colour.
struct RgbaPlanes {
  uint32_t size = 0;
  std::vector<uint8_t> red, green, blue, alpha;
};

// `count` layers, bottom-most first; layer 0 is an opaque background, the others are
// silhouettes covering most of the canvas. Uses every core for the few seconds it takes.
std::vector<RgbaPlanes> renderBenchLayers(uint32_t size, int count, uint64_t seed);

// The layers stacked with Normal blending ("over", straight alpha): the document composite.
RgbaPlanes compositeOver(const std::vector<RgbaPlanes>& layers);

}  // namespace slabfarm::bench
