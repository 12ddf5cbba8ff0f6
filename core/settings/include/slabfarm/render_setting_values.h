// The value parsers of render settings whose text is more than a number: image size, frame
// range, layer list, depth, output format, transfer. The settings table (render_setting_table.h)
// reads flags, job keys and the wire through them, so a value means the same, and fails the
// same way, wherever it comes from.
//
// Errors are the reason only ("must be 8, 16 or 32"): the caller names the key or the flag and
// the value. Thread contract: pure functions.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "slabfarm/layer_encoding.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/psd_writer.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm {

struct ImageSize {
  uint32_t width = 0, height = 0;
};
struct FrameRange {
  int32_t first = 0, last = 0;  // inclusive
};

// "1920x1080": each side 1..kMaxImageSide.
Result<ImageSize> parseImageSize(std::string_view text);
// "1-24" or "7": frame numbers 0..2^31-1, first <= last.
Result<FrameRange> parseFrameRange(std::string_view text);
// "diffuse,lights,coverage" (layerContentName spellings, '-' for '_' also accepted, spaces
// around commas ignored), "default" (defaultLayers()), "all" (allStandardLayers()) or "none".
// "default" and "all" may be combined with names ("default,group_id"). The result is in spec
// order whatever the order given, without repeats: the layers stack as the standard modes need.
Result<std::vector<LayerContent>> parseLayerList(std::string_view text);
Result<int> parseDepth(std::string_view text);               // "8", "16", "32"
Result<OutputFormat> parseOutputFormat(std::string_view text);  // "psd", "psb", "auto", "exr"
Result<LayerTransfer> parseTransfer(std::string_view text);  // "srgb", "linear"
Result<ShadingRate> parseShadingRate(std::string_view text);  // "facet", "subpixel"

// The text forms the parsers read back: "auto", "psd", "psb", "exr"; "srgb", "linear"; "unknown"
// for a value outside the enumeration.
const char* outputFormatText(OutputFormat format);
const char* transferText(LayerTransfer transfer);
const char* shadingRateText(ShadingRate shading);

}  // namespace slabfarm
