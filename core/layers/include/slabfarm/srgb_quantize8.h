// srgbQuantize8: a linear float to its 8-bit sRGB sample, exactly quantize8(srgbEncode(x)) for
// every float, from a table instead of a pow per sample (the encode step of every 8-bit colour
// layer calls it for each of its samples).
// The table is built once, on first use, from the exact function: the smallest float giving
// each of the 255 non-zero samples, found by bisection over the floats' bit patterns, and a
// lookup by a float's top 17 bits saying which sample its bucket starts at. Where a bucket holds
// more than one threshold the exact function answers. Thread contract: pure; the table's
// construction is a thread-safe static.
#pragma once

#include <cstdint>

namespace slabfarm {

uint8_t srgbQuantize8(float linear);

}  // namespace slabfarm
