// assembleFrame: a frame's PSD document from its slab results and its Proc layers — the one
// place where slabs become a document, for the in-process render and the farm's master alike.
// Thread contract: a pure function of its arguments.
#pragma once

#include <vector>

#include "slabfarm/layer_encoding.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/psd_document.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/slab_result.h"
#include "slabfarm/status.h"

namespace slabfarm {

// The frame's PSD document from its slab results (any order; they must tile [0, height)) and
// the Proc phase's layers (by registry index, as renderProcessedLayers gives them; empty when
// there are none). Layers in creation order with their names and modes (docs/psd-output.md); data
// layers in their visible encoding at 8/16 bits. The composite is what the file shows: the
// slabs' final image with the visible custom and Proc layers blended onto it
// (composite_blend.h); the ICC profile is the document encoding's (docs/psd-profile.md).
// The rows are moved out.
Result<PsdDocument> assembleFrame(const LayerRegistry& layers, const RenderSettings& settings,
                                  std::vector<SlabResult> slabs,
                                  std::vector<EncodedLayerChannels> processed = {});

}  // namespace slabfarm
