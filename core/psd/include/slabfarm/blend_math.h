// Blend math: what a Photoshop blend mode does to one pixel, so the stored composite can be
// what an editor shows (docs/psd-output.md, "Composite").
//
// The formulas are the separable and non-separable modes of the PDF blend-mode specification
// (ISO 32000, 11.3.5) plus Photoshop's own (linear dodge/burn, vivid/linear/pin light, hard
// mix, subtract, divide, darker/lighter colour), the set psd-tools implements. Values are the
// stored samples scaled to [0, 1] (any float at 32 bits); nothing is clamped here, the
// quantiser clamps 8/16-bit results, so a 32-bit document adds without a ceiling as Photoshop's
// 32-bit mode does. Dissolve blends as normal (its noise is Photoshop's, not reproducible).
// Pure functions; thread-safe.
#pragma once

#include <cstdint>

namespace slabfarm {

// Whether blendPixel knows `key` (every layer mode of blendModes(); not pass-through).
bool canBlend(uint32_t key);

// The blended colour B(cb, cs) of backdrop cb and source cs (RGB), before alpha and opacity:
// the result over an opaque backdrop is cb + a * (B - cb) (blendOver). REQUIRES canBlend(key).
void blendPixel(uint32_t key, const float cb[3], const float cs[3], float out[3]);

// Source cs with alpha `alpha` (layer alpha times opacity) blended onto opaque backdrop cb,
// in place: cb = (1 - alpha) cb + alpha B(cb, cs). REQUIRES canBlend(key).
void blendOver(uint32_t key, float cb[3], const float cs[3], float alpha);

}  // namespace slabfarm
