// The sRGB transfer curve (IEC 61966-2-1): how 8/16-bit colour samples relate to the
// renderer's linear values. The layer encoder, the texture sampler and the demo scene's
// textures use it, so it sits at the bottom of the library graph.
// Thread contract: pure functions.
#pragma once

namespace slabfarm {

// 12.92·x up to the knee 0.0031308, else 1.055·x^(1/2.4) − 0.055.
// Defined for every float (negative values continue the linear segment; NaN stays NaN).
float srgbEncode(float linear);
// Its inverse: x / 12.92 up to 0.04045, else ((x + 0.055) / 1.055)^2.4.
float srgbDecode(float encoded);

}  // namespace slabfarm
