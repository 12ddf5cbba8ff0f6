// The job the slab-result fuzz target checks results against, shared with the seed writer so
// that the seeds are results of that job: three layers (the middle one a Proc layer, which
// travels no rows) and the assigned rows [kJobY0, kJobY1). Test-only.
#pragma once

#include <cstdint>
#include <cstdlib>

#include "slabfarm/layer_registry.h"

namespace slabfarm::fuzz {

inline constexpr uint32_t kJobY0 = 8, kJobY1 = 11;

inline LayerRegistry jobRegistry() {
  LayerRegistry r;
  LayerDescription d;
  d.name = "Diffuse";
  if (!r.create(d).ok()) std::abort();
  d.name = "Glow";
  d.flags = kLayerFlagLayer | kLayerFlagProcess;
  if (!r.create(d).ok()) std::abort();
  d.name = "Depth";
  d.flags = kLayerFlagLayer;
  if (!r.create(d).ok()) std::abort();
  return r;
}

}  // namespace slabfarm::fuzz
