// blendOntoComposite: layers blended onto a document's stored composite the way an editor
// composites visible layers over what lies below them, so the composite is what the file shows
// (docs/psd-output.md, "Composite"). Used for the layers the render's final image does not
// already contain: the Proc phase's layers and shaders' visible custom layers.
// Thread contract: a pure function of its arguments (it replaces doc.composite).
#pragma once

#include <vector>

#include "slabfarm/psd_document.h"
#include "slabfarm/status.h"

namespace slabfarm {

// Blends `layers` (bottom first; borrowed) in order onto doc.composite's colour, in the
// document's stored encoding (blend_math.h): per pixel cb = (1 - a) cb + a B(cb, cs), with a
// the layer's alpha times its opacity, inside the layer's rectangle. Rows are then quantised
// once (quantize8/16/32) and stored as one encoded block per channel with `compression`.
// REQUIRES: doc.compositeHasAlpha is false (an opaque composite). Layers must not be groups
// or clipped, and their blend keys must satisfy canBlend; otherwise nothing changes and the
// error names the layer. Corrupt encoded rows are an error naming the layer and the row.
Status blendOntoComposite(PsdDocument& doc, const std::vector<const PsdLayer*>& layers,
                          PsdCompression compression);

}  // namespace slabfarm
