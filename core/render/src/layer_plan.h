// LayerPlan: how a job renders each of its layers, decided once when the FrameRenderer is
// made — which layers carry pixels into the PSD, which keep sub-pixel storage in a slab and
// which are resolved per pixel while tracing, whether the slab runs in shader mode (layer
// shaders fill layers or watch slabs), and the layers' distinct pass ranges, whose contents a
// sub-pixel computes once (docs/rendering.md, "One slab").
// Also the slab height the memory budget gives when settings.slabRows is 0.
// Ownership: plain values, by registry index; borrows nothing. Thread contract: immutable after
// planLayers, read by any number of threads.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "slabfarm/layer_registry.h"
#include "slabfarm/layer_shader.h"
#include "slabfarm/pixel_filter.h"
#include "slabfarm/render_settings.h"
#include "standard_layers.h"

namespace slabfarm {

struct LayerPlan {
  std::vector<LayerResolve> resolveRule;  // by registry index
  std::vector<char> stored;               // by registry index: sub-pixels kept in the slab
  std::vector<char> written;              // by registry index: pixels rendered into the PSD
  // Shaders take part in the slab (FillLayers, SlabLayers, or layers the per-pixel path cannot
  // fill): every layer is stored and the passes run one after another over the slab.
  bool shaderMode = false;
  bool directComposite = false;  // the final colour is resolved per pixel too (no storage)
  std::vector<std::pair<int32_t, int32_t>> ranges;  // the layers' distinct pass ranges
  std::vector<uint32_t> rangeOf;          // by registry index: index into ranges
  std::vector<char> passOneIn;            // by range: whether it holds pass 1
  std::vector<const LayerShader*> fillShaders;  // the FillLayers shaders, in the job's order

  // Whether a slab keeps any sub-pixels (then it also traces the filter's guard band).
  bool anyStored() const;
};

// The plan for the registry's layers and the job's shaders under `filter`.
LayerPlan planLayers(const LayerRegistry& registry, const std::vector<std::unique_ptr<LayerShader>>& shaders,
                     const PixelFilter& filter);

// The bytes of stored sub-pixels (and shader-mode passes) a slab holds per pixel row.
size_t storedBytesPerPixelRow(const RenderSettings& settings, const LayerPlan& plan, const LayerRegistry& registry);

// settings.slabRows (at most the height), or when 0 as many rows as keep a slab's stored
// sub-pixels within the cache budget, at most kMaxAutoSlabRows.
uint32_t chooseSlabRows(const RenderSettings& settings, const LayerPlan& plan, const LayerRegistry& registry);

}  // namespace slabfarm
