// LayerFill: one sub-pixel's Phong pass when layer shaders fill layers (spec §3.4 and §4,
// docs/shader-api.md "Shading"). In order:
//   1. the host's standard layers active in the pass take its contribution (sums add
//      w_p * property_p; first-surface contents are set by the first surface in range);
//   2. each FillLayers shader active in the pass (one of its layers' layerTransRange holds it)
//      is called with HostLayerShade bound to this sub-pixel and pass;
//   3. what the shaders SET as properties is applied: a colour component re-derives the pass's
//      shade colour, and the standard layers' share of the pass is recomputed from the changed
//      properties (unless a shader SET that layer itself).
// The caller composites the pass afterwards (w_p * shade_p), so SET_PROPERTY of the shade
// colour changes the final image.
//
// Ownership: borrows the registry and the shaders, which outlive it. Thread contract: runPass is
// const and runs on any number of threads at once, each with its own FillScratch and distinct
// sub-pixels; HostLayerShade finds its call through a thread_local set around each shader call.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "slabfarm/layer_registry.h"
#include "slabfarm/layer_shader.h"
#include "slabfarm/slab_layer_storage.h"
#include "slabfarm/status.h"
#include "subpixel_tracer.h"

namespace slabfarm {

// One sub-pixel and its passes (which FillLayers may change through SET_PROPERTY).
struct SubpixelPasses {
  uint32_t sx = 0;  // global sub-pixel coordinates
  int64_t sy = 0;
  uint32_t px = 0, py = 0;
  std::span<PassShade> passes;
  uint64_t facetMask = 0;  // the sub-pixels of its pixel showing its first surface's facet
};

// Per-thread working memory of LayerFill (sized by the first call).
struct FillScratch {
  uint64_t serial = 0;                  // one per runPass call: what the stamps compare with
  std::vector<uint64_t> prevStamp;      // by layer: prev[] holds this call's value
  std::vector<uint64_t> setStamp;       // by layer: a shader SET it in this call
  std::vector<std::array<float, 4>> prev;  // by layer: the content before the pass
};

class LayerFill {
 public:
  // `stored`: by registry index, whether the layer has sub-pixel storage in the slab.
  // `fillShaders`: the shaders with the FillLayers feature, in the job's order.
  LayerFill(const LayerRegistry& registry, std::vector<char> stored,
            std::vector<const LayerShader*> fillShaders);

  // Runs pass `pass` (1-based, <= sub.passes.size()) of one sub-pixel. Errors: a shader's
  // non-zero return, or the first HostLayerShade call it made that was refused.
  Status runPass(SlabLayerStorage& storage, const SubpixelPasses& sub, uint32_t pass,
                 FillScratch& scratch) const;

  const LayerRegistry& registry() const { return registry_; }
  bool stored(size_t index) const { return stored_[index] != 0; }

 private:
  struct ShaderRanges {
    const LayerShader* shader;
    std::vector<std::pair<int32_t, int32_t>> ranges;  // of its layers; empty: every pass
  };
  bool shaderActive(const ShaderRanges& s, uint32_t pass) const;

  const LayerRegistry& registry_;
  std::vector<char> stored_;
  std::vector<size_t> standardLayers_;  // stored layers with a standard content
  std::vector<std::pair<int32_t, int32_t>> ranges_;  // distinct ranges of standardLayers_
  std::vector<uint32_t> rangeOf_;       // by layer index: into ranges_
  std::vector<ShaderRanges> shaders_;
};

}  // namespace slabfarm
