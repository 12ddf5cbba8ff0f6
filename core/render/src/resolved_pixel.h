// Resolved pixels: the rules that turn a pixel's sub-pixels into the a, r, g, b a slab's pixel
// rows hold, shared by the per-pixel resolve while tracing (slab_trace.h) and the resolve of
// stored layers (slab_layer_resolve.h) — so both give the same bytes:
//   - the stored form: r, g, b, a, opaque layers with alpha exactly 1, -0 written as +0 (so
//     "never written" and "written as zeros" give the same bytes);
//   - group ID's majority vote (ties: the first in scan order);
//   - a shader's own layers' straight alpha (filtered premultiplied, then divided).
// Pure functions; thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>

#include "slabfarm/layer_registry.h"
#include "slabfarm/slab_layer_storage.h"
#include "standard_layers.h"

namespace slabfarm {

// A resolved a, r, g, b value stored as the PSD layer's r, g, b, a (see above).
void storeResolvedPixel(const float argb[4], bool opaque, float* rgba);

// The value most of the n ids hold (ties: the one seen first in scan order).
float majority(const float* ids, uint32_t n);

// Colour layers (and coverage, motion, pixel mask, the composite) are opaque by definition.
bool opaqueLayer(LayerResolve rule, LayerContent content);

// A shader's own layer holds straight colour with its alpha (a depth of 8 where a surface is,
// alpha 0 elsewhere): it is filtered premultiplied and divided by the filtered alpha, so an edge
// pixel keeps the value (8, at alpha 1/4) instead of a blend with the nothing beside it (2).
inline bool straightAlpha(const RegisteredLayer& layer) { return layer.description.content == LayerContent::kCustom; }
void unpremultiply(float argb[4]);

// A pixel of a stored layer resolved by the pixel's own sub-pixels (the rules other than the
// filter): `floats` holds the slab's sub-pixels as a, r, g, b (not used for the pixel mask,
// whose bits are read from `storage`).
void resolveOwnSubpixels(LayerResolve rule, const float* floats, const SlabLayerStorage& storage, size_t li,
                         uint32_t S, uint32_t px, uint32_t py, float argb[4]);

}  // namespace slabfarm
