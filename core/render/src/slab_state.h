// The state a slab's steps share (frame_renderer.cpp runs them: trace, resolve, encode):
//   SlabContext  what every step reads — borrowed from the FrameRenderer for one renderSlab;
//   SlabBuffers  the slab's working memory from trace to encode, owned by renderSlab.
// Thread contract: a step's parallel items read the context and write only the parts of the
// buffers their item owns (a pixel run, a plane's row, a plane); between steps the pool's
// return orders every write before the next step's reads.
#pragma once

#include <cstddef>
#include <vector>

#include "layer_plan.h"
#include "slab_plan.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/psd_document.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/slab_layer_storage.h"
#include "slabfarm/slab_resolve.h"
#include "subpixel_tracer.h"

namespace slabfarm {

struct SlabContext {
  const RenderSettings& settings;
  const LayerRegistry& registry;
  const LayerPlan& layers;
  const FrameContext& frame;           // the current frame's camera, samples and ray scene
  const SlabResolver& colourResolver;  // the job's filter
  PsdCompression compression;          // of every encoded channel row
};

struct SlabBuffers {
  SlabBuffers(const LayerRegistry& registry, const LayerPlan& layers, const SlabPlan& plan)
      : storage(registry, plan.subW, plan.firstRow, plan.anyStored ? plan.rows : 0, layers.stored),
        pixels(registry.layers().size() + 1),
        finalColour(layers.directComposite ? 0 : size_t(plan.subW) * plan.rows * 4, 0.0f),
        anyWritten(registry.layers().size(), 0) {
    for (size_t li = 0; li < pixels.size(); ++li)
      if (li == compositePlane() || layers.written[li]) pixels[li].assign(size_t(plan.outRows) * plan.W * 4, 0.0f);
  }

  size_t compositePlane() const { return pixels.size() - 1; }

  SlabLayerStorage storage;                // the stored layers' sub-pixels (guard band included)
  // By plane (registry index, then the composite): the slab's own rows as r, g, b, a floats;
  // empty for a layer the slab does not carry. Encoding frees each plane.
  std::vector<std::vector<float>> pixels;
  std::vector<float> finalColour;          // a, r, g, b per stored sub-pixel; empty when direct
  std::vector<char> anyWritten;            // by registry index: a sub-pixel differs from the default
};

}  // namespace slabfarm
