// The encode step of a slab: every plane the slab carries (its layers and the composite)
// becomes PSD channel rows — data layers first turned into their visible 8/16-bit form — so a
// SlabResult is final file bytes (encodeLayerRows, docs/layer-encoding.md). Each plane's
// floats are freed once it is encoded.
// Work items are planes; each writes only its own entry of the result.
// Thread contract: runs its items on the thread pool; call from the renderSlab thread.
#pragma once

#include "slab_plan.h"
#include "slab_state.h"
#include "slabfarm/slab_result.h"
#include "slabfarm/status.h"

namespace slabfarm {

// Fills result.layers (by registry index; empty for layers the slab does not carry) and
// result.composite. Errors: of the lowest failing plane.
Status encodeSlabLayers(const SlabContext& context, const SlabPlan& plan, SlabBuffers& buffers, SlabResult& result);

}  // namespace slabfarm
