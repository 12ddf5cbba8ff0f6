// SlabResult: one slab's output as the renderer hands it on — pixel rows [y0, y1) of every
// written layer plus the composite, already encoded as PSD channel rows — and the render
// statistics that travel with it. The renderer makes them; frame assembly, the farm's wire
// codec and the master consume them, so the type sits below all of them.
// Ownership: a SlabResult owns its encoded rows (plain movable data).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "slabfarm/layer_encoding.h"
#include "slabfarm/layer_registry.h"

namespace slabfarm {

// Rays cast, by kind: primary, shadow, reflection, refraction.
constexpr int kRenderRayKinds = 4;
const char* renderRayKindName(int kind);  // "primary", "shadow", "reflection", "refraction"

struct RenderStatistics {
  std::array<uint64_t, kRenderRayKinds> rays{};
  double traceSeconds = 0;     // wall time tracing and shading sub-pixels
  double resolveSeconds = 0;   // wall time anti-aliasing all layers
  double encodeSeconds = 0;    // wall time encoding PSD rows
  std::vector<double> resolveSecondsPerLayer;  // by LayerRegistry index (thread-seconds)
  RenderStatistics& operator+=(const RenderStatistics& other);
};

// Whether a slab result carries rows for this layer: written (LFLAG_LAYER), with pixel data, not
// post-processed (those come from the Proc phase) and not a group.
bool slabCarriesLayer(const RegisteredLayer& layer);

// One slab's output: pixel rows [y0, y1) of every written layer plus the composite, encoded.
struct SlabResult {
  int32_t frame = 0;
  uint32_t y0 = 0, y1 = 0;
  std::vector<EncodedLayerChannels> layers;  // by LayerRegistry index; empty for no-pixel layers
  EncodedLayerChannels composite;
  RenderStatistics statistics;
};

}  // namespace slabfarm
