// SlabResult's helpers (slabfarm/slab_result.h).
#include "slabfarm/slab_result.h"

namespace slabfarm {

bool slabCarriesLayer(const RegisteredLayer& l) {
  return (l.description.flags & kLayerFlagLayer) && l.elementBytes > 0 && !(l.description.flags & kLayerFlagProcess) &&
         !l.isParent;
}

const char* renderRayKindName(int kind) {
  static const char* const kNames[kRenderRayKinds] = {"primary", "shadow", "reflection", "refraction"};
  return kind >= 0 && kind < kRenderRayKinds ? kNames[kind] : "unknown";
}

RenderStatistics& RenderStatistics::operator+=(const RenderStatistics& o) {
  for (int k = 0; k < kRenderRayKinds; ++k) rays[size_t(k)] += o.rays[size_t(k)];
  traceSeconds += o.traceSeconds;
  resolveSeconds += o.resolveSeconds;
  encodeSeconds += o.encodeSeconds;
  if (resolveSecondsPerLayer.size() < o.resolveSecondsPerLayer.size())
    resolveSecondsPerLayer.resize(o.resolveSecondsPerLayer.size(), 0.0);
  for (size_t i = 0; i < o.resolveSecondsPerLayer.size(); ++i) resolveSecondsPerLayer[i] += o.resolveSecondsPerLayer[i];
  return *this;
}

}  // namespace slabfarm
