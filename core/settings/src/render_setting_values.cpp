// The value parsers of render settings (slabfarm/render_setting_values.h).
#include "slabfarm/render_setting_values.h"

#include <algorithm>
#include <limits>
#include <string>

#include "setting_text.h"
#include "slabfarm/render_settings.h"

namespace slabfarm {
namespace {

using settings_text::parseWholeNumber;
using settings_text::trimBlanks;

Status bad(std::string reason) { return Status::invalidArgument(std::move(reason)); }

std::string knownLayerNames() {
  std::string names;
  for (int c = int(LayerContent::kDiffuse); c <= int(LayerContent::kMotionBlur); ++c)
    names += std::string(layerContentName(LayerContent(c))) + ", ";
  return names + "or all, default, none";
}

}  // namespace

Result<ImageSize> parseImageSize(std::string_view text) {
  const size_t x = text.find_first_of("xX");
  uint32_t w = 0, h = 0;
  bool wOver = false, hOver = false;
  if (x == std::string_view::npos || !parseWholeNumber(text.substr(0, x), w, wOver) ||
      !parseWholeNumber(text.substr(x + 1), h, hOver)) {
    return bad("expected WIDTHxHEIGHT such as 1920x1080");
  }
  const std::string range = "must be 1.." + std::to_string(kMaxImageSide);
  if (wOver || w < 1 || w > kMaxImageSide) return bad("width " + range);
  if (hOver || h < 1 || h > kMaxImageSide) return bad("height " + range);
  return ImageSize{w, h};
}

Result<FrameRange> parseFrameRange(std::string_view text) {
  const size_t dash = text.find('-');
  const std::string_view firstText = text.substr(0, dash);
  const std::string_view lastText =
      dash == std::string_view::npos ? firstText : text.substr(dash + 1);
  int32_t first = 0, last = 0;
  bool firstOver = false, lastOver = false;
  if (!parseWholeNumber(firstText, first, firstOver) ||
      !parseWholeNumber(lastText, last, lastOver) || firstText.front() == '-' ||
      lastText.front() == '-') {
    return bad("expected FIRST-LAST or FRAME such as 1-24 or 7 (frame numbers 0 or more)");
  }
  if (firstOver || lastOver) {
    return bad("frame numbers must be at most " +
               std::to_string(std::numeric_limits<int32_t>::max()));
  }
  if (first > last) return bad("the first frame is after the last");
  return FrameRange{first, last};
}

Result<std::vector<LayerContent>> parseLayerList(std::string_view text) {
  if (trimBlanks(text).empty()) return bad("empty list (none asks for no layers)");
  bool want[kLayerContentCount] = {};
  bool none = false, others = false;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    std::string item(trimBlanks(text.substr(start, comma - start)));
    start = comma + 1;
    std::replace(item.begin(), item.end(), '-', '_');
    if (item.empty()) return bad("empty name in the list");
    if (item == "none") {
      none = true;
      continue;
    }
    others = true;
    if (item == "default" || item == "all") {
      for (LayerContent c : item == "all" ? allStandardLayers() : defaultLayers())
        want[int(c)] = true;
      continue;
    }
    int found = -1;
    for (int c = 0; c < kLayerContentCount; ++c) {
      if (item == layerContentName(LayerContent(c))) found = c;
    }
    if (found == int(LayerContent::kCustom))
      return bad("'custom' is not a standard content (custom layers come from shaders)");
    if (found < 0) return bad("unknown layer '" + item + "' (" + knownLayerNames() + ")");
    want[found] = true;
  }
  if (none && others) return bad("none cannot be combined with layer names");
  std::vector<LayerContent> layers;
  for (int c = 0; c < kLayerContentCount; ++c) {
    if (want[c]) layers.push_back(LayerContent(c));
  }
  return layers;
}

Result<int> parseDepth(std::string_view text) {
  if (text == "8") return 8;
  if (text == "16") return 16;
  if (text == "32") return 32;
  return bad("must be 8, 16 or 32");
}

Result<OutputFormat> parseOutputFormat(std::string_view text) {
  if (text == "psd") return OutputFormat::kPsd;
  if (text == "psb") return OutputFormat::kPsb;
  if (text == "auto") return OutputFormat::kAutomatic;
  if (text == "exr") return OutputFormat::kExr;
  return bad("must be psd, psb, auto or exr");
}

Result<LayerTransfer> parseTransfer(std::string_view text) {
  if (text == "srgb") return LayerTransfer::kSrgb;
  if (text == "linear") return LayerTransfer::kLinear;
  return bad("must be srgb or linear");
}

Result<ShadingRate> parseShadingRate(std::string_view text) {
  if (text == "facet") return ShadingRate::kFacet;
  if (text == "subpixel") return ShadingRate::kSubpixel;
  return bad("must be facet or subpixel");
}

const char* outputFormatText(OutputFormat format) {
  switch (format) {
    case OutputFormat::kAutomatic: return "auto";
    case OutputFormat::kPsd: return "psd";
    case OutputFormat::kPsb: return "psb";
    case OutputFormat::kExr: return "exr";
  }
  return "unknown";
}

const char* transferText(LayerTransfer transfer) {
  switch (transfer) {
    case LayerTransfer::kSrgb: return "srgb";
    case LayerTransfer::kLinear: return "linear";
  }
  return "unknown";
}

const char* shadingRateText(ShadingRate shading) {
  switch (shading) {
    case ShadingRate::kFacet: return "facet";
    case ShadingRate::kSubpixel: return "subpixel";
  }
  return "unknown";
}

}  // namespace slabfarm
