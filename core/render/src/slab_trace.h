// The per-pixel trace of a slab (the path without layer shaders, docs/rendering.md "One
// slab"): every pixel of the slab's traced rows is traced, and while its S x S sub-pixels are
// at hand
//   - the stored layers (colour under a wide filter) get their sub-pixel elements, and the
//     final colour its sub-pixels, for the resolve step;
//   - every other written layer of the slab's own rows is resolved right away (summed, voted
//     or mask-shared over the pixel's own sub-pixels), so its sub-pixels are never stored.
// Work items are runs of SlabPlan::kPixelsPerItem pixels of one row; every sum runs inside one
// pixel in sub-pixel order, so the bytes do not depend on the threads.
// Thread contract: runs the items on the thread pool; worker w uses workers.scratch(w).
#pragma once

#include "slab_plan.h"
#include "slab_state.h"
#include "trace_workers.h"

namespace slabfarm {

// Fills buffers.storage, buffers.finalColour, buffers.pixels (the layers resolved per pixel and,
// when direct, the composite) and buffers.anyWritten (the stored layers some sub-pixel wrote).
void traceSlabPerPixel(const SlabContext& context, const SlabPlan& plan, SlabBuffers& buffers,
                       TraceWorkers& workers);

}  // namespace slabfarm
