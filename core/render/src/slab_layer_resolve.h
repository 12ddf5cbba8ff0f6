// The resolve step of a slab: every stored layer (and the final colour, when it is stored)
// becomes the slab's own pixel rows — the job's filter for colour (SlabResolver), the pixel's
// own sub-pixels for the other rules (resolved_pixel.h). Layers not stored as a, r, g, b
// floats, and a shader's own straight-alpha layers, are converted to premultiplied floats
// first. A stored layer no sub-pixel of the slab wrote is filled with its default instead,
// which gives the same bytes (docs/rendering.md, "One slab").
// Work items are (plane, row) pairs; each reads only storage and writes only its own row, and
// the filter's sums run in the same order wherever a slab starts.
// Thread contract: runs its items on the thread pool; call from the renderSlab thread.
#pragma once

#include <vector>

#include "slab_plan.h"
#include "slab_state.h"
#include "slabfarm/status.h"

namespace slabfarm {

// Resolves into buffers.pixels; adds each layer's resolve time (thread-seconds) to
// secondsPerLayer (by registry index). Errors: the filter's, of the lowest failing row.
Status resolveStoredLayers(const SlabContext& context, const SlabPlan& plan, SlabBuffers& buffers,
                           std::vector<double>& secondsPerLayer);

}  // namespace slabfarm
