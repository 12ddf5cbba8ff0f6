// Layer encoding: turns a layer's resolved float pixels into the PSD channel rows a slab
// result carries (docs/rendering.md, docs/psd-output.md), plus the standard blend modes and names of the host's
// layers and the visible form of data contents in 8/16-bit documents (docs/layer-encoding.md).
//
// Colour is linear inside the renderer. 8- and 16-bit documents store colour sRGB-encoded
// (IEC 61966-2-1) by default or linear on request; alpha is always linear; 32-bit documents
// store linear floats. Quantisation rounds to nearest and clamps to [0, 1]; NaN becomes 0 at
// every depth (a NaN in a PSD breaks Photoshop's compositing).
//
// encodeLayerRows produces, for pixel rows [y0, y1) of a layer, exactly the rows writePsd would
// write from whole planes of the same samples: the master concatenates the slabs' blocks per
// channel (assembleEncodedChannels) and hands them to writePsd as ChannelData::encoded.
// Ownership: inputs are borrowed for the call; results are returned by value.
// Thread contract: pure functions; safe to call from any number of threads at once.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "slabfarm/layer_registry.h"
#include "slabfarm/psd_document.h"
#include "slabfarm/psd_row_codec.h"
#include "slabfarm/srgb.h"
#include "slabfarm/status.h"

namespace slabfarm {

// How 8/16-bit colour samples relate to the renderer's linear values. 32-bit is always linear.
enum class LayerTransfer { kSrgb, kLinear };

// The sRGB curve itself (srgbEncode, srgbDecode) is slabfarm/srgb.h.

// Samples are quantised with quantize8/16/32 of psd_row_codec.h.

// One linear colour value as the sample of a `depth`-bit document with `transfer`
// (sRGB-encode for kSrgb at 8/16 bits, then quantise). Alpha uses kLinear.
uint16_t colourSample(float linear, int depth, LayerTransfer transfer);  // depth 8 or 16

struct LayerEncodeFormat {
  int depth = 8;                                      // 8, 16 or 32
  LayerTransfer transfer = LayerTransfer::kSrgb;      // 8/16-bit colour: contentTransfer()
  PsdCompression compression = PsdCompression::kRle;  // psdChannelCompression(width, ...)
};

// A layer's four PSD channels over some rows, in the order of the record (-1, 0, 1, 2).
struct EncodedLayerChannels {
  EncodedRows alpha, red, green, blue;
};

// Encodes pixel rows [y0, y1) of one layer, W = width pixels each: `pixels` holds
// (y1 − y0)·W·4 floats, RGBA interleaved, straight (not premultiplied) alpha, linear colour.
// Errors (bad depth, width, row range, missing pixels) name the argument.
Result<EncodedLayerChannels> encodeLayerRows(const float* pixels, int width, int y0, int y1,
                                             const LayerEncodeFormat& format);

// The same rows for the document's composite when it has alpha: colour quantised, then matted
// over white with the quantised alpha (matteRowOverWhite), as the writer stores the merged
// image and requires of encoded composite rows. An opaque composite (compositeHasAlpha false)
// takes encodeLayerRows' colour channels instead.
Result<EncodedLayerChannels> encodeCompositeRows(const float* pixels, int width, int y0,
                                                 int y1, const LayerEncodeFormat& format);

// The channels of a layer from its slabs' results, top slab first (moved out of `slabs`).
RgbaChannels assembleEncodedChannels(std::vector<EncodedLayerChannels> slabs);

// Standard blend mode of a host layer (docs/psd-output.md): diffuse, shade colour, data contents and
// custom 'norm'; lights 'mul '; the other colour contents 'lddg'.
uint32_t standardBlendKey(LayerContent content);
// The name a standard layer gets in the PSD: "Diffuse", "Lights", "Group ID", ...
std::string_view standardLayerName(LayerContent content);

// Coverage, group ID, UV, pixel mask and motion blur: data, not colour.
bool isDataContent(LayerContent content);
// The transfer a layer of `content` is written with: data contents are always linear (their
// samples are values, not light); every other content uses the job's transfer.
LayerTransfer contentTransfer(LayerContent content, LayerTransfer jobTransfer);

// Visible encodings of data contents for 8/16-bit documents (docs/layer-encoding.md); 32-bit
// documents store the raw values instead. Each returns straight RGBA in [0, 1], to be
// written with LayerTransfer::kLinear.
using Rgba = std::array<float, 4>;
constexpr float kMotionVisibleScale = 64.0f;  // pixels of motion at the edge of the range

Rgba coverageVisible(float coverage);                  // grey = coverage, alpha 1
Rgba groupIdVisible(uint32_t id);                      // hashed colour; id 0 → (0, 0, 0, 0)
Rgba uvVisible(float u, float v, float natural);       // (u, v, 0, natural)
Rgba motionVisible(float dx, float dy, float scale = kMotionVisibleScale);
// A pixel mask of s·s bits (s = subpixels 1..8) packed in `bits`, bit i of the mask is bit
// (i % 8) of bits[i / 8]: grey = popcount / (s·s), alpha 1. Bits past s·s are ignored.
Rgba pixelMaskVisible(const uint8_t* bits, size_t bytes, int subpixels);

// A row of resolved data pixels (RGBA floats as the layer stores them: coverage in r; the group
// ID in r as an integral float; u, v, natural flag in r, g, a; motion dx, dy in r, g) in its
// visible form, in place. Pixel masks are not float rows: use pixelMaskVisible. Errors name
// a content that has no float visible form.
Status makeDataRowVisible(LayerContent content, float* pixels, size_t width,
                          float motionScale = kMotionVisibleScale);

}  // namespace slabfarm
