// Layer elements: one sub-pixel's value of a layer in its storage form (EI_LayerInfoRec's data
// type) and as the ARGB_Real every content travels as through HostLayerShade (docs/shader-api.md,
// "Shading").
//   LDATA_ARGB_REAL  the four floats a, r, g, b as stored
//   LDATA_ARGBS8     bytes A, R, G, B: round(clamp(v, 0, 1) * 255); read back as byte / 255
//   LDATA_RGB8       bytes R, G, B likewise; reads with a = 1
//   LDATA_CUSTOM     the first min(size, 16) bytes of the ARGB_Real's memory, the rest zero —
//                    except the pixel mask (64 bits): r, g, b, a hold bits 0-15, 16-31, 32-47,
//                    48-63 as integers, which floats hold exactly
// Pure functions; thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>

#include "slabfarm/layer_registry.h"

namespace slabfarm {

// Reads the element at `element` (the layer's elementBytes) as a, r, g, b.
void elementToArgb(const RegisteredLayer& layer, const uint8_t* element, float argb[4]);
// Writes a, r, g, b into the element in the layer's storage form.
void argbToElement(const RegisteredLayer& layer, const float argb[4], uint8_t* element);

// The pixel mask's 64 bits as a, r, g, b (see above) and back.
void pixelMaskToArgb(uint64_t bits, float argb[4]);
uint64_t pixelMaskFromArgb(const float argb[4]);

}  // namespace slabfarm
