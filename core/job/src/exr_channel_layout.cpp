// The channels of a frame's EXR (slabfarm/exr_channel_layout.h, docs/exr-output.md).
#include "slabfarm/exr_channel_layout.h"

#include <set>

namespace slabfarm {
namespace {

using C = PsdComponent;

std::vector<ExrChannel> named(const std::string& prefix, ExrSampleType type,
                              std::initializer_list<std::pair<const char*, PsdComponent>> channels) {
  std::vector<ExrChannel> out;
  for (const auto& [name, component] : channels)
    out.push_back({prefix.empty() ? name : prefix + "." + name, component, type});
  return out;
}

std::vector<ExrChannel> rgba(const std::string& prefix, ExrSampleType type) {
  return named(prefix, type, {{"R", C::kRed}, {"G", C::kGreen}, {"B", C::kBlue}, {"A", C::kAlpha}});
}

// The channels a layer of `content` gets: what the 32-bit layer holds where (docs/rendering.md),
// under OpenEXR's names where it has one (A for a coverage fraction, id for an object id).
std::vector<ExrChannel> channelsOf(LayerContent content, const std::string& prefix) {
  const ExrSampleType f = ExrSampleType::kFloat;
  switch (content) {
    case LayerContent::kCoverage: return named(prefix, f, {{"A", C::kRed}});
    case LayerContent::kGroupId: return named(prefix, f, {{"id", C::kRed}});
    case LayerContent::kUv: return named(prefix, f, {{"U", C::kRed}, {"V", C::kGreen}, {"natural", C::kAlpha}});
    case LayerContent::kMotionBlur: return named(prefix, f, {{"X", C::kRed}, {"Y", C::kGreen}});
    case LayerContent::kPixelMask: return rgba(prefix, f);  // the mask's four 16-bit chunks
    case LayerContent::kCustom: return rgba(prefix, f);     // a shader's: no telling what it holds
    default: return rgba(prefix, ExrSampleType::kHalf);     // colour
  }
}

// Whether the frame's document holds pixels for this layer (as assembleFrame builds it).
bool hasPixels(const RegisteredLayer& l) {
  if (!(l.description.flags & kLayerFlagLayer)) return false;
  return (l.description.flags & kLayerFlagProcess) || (l.elementBytes > 0 && !l.isParent);
}

}  // namespace

std::string exrLayerName(std::string_view name) {
  std::string out;
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-') {
      out += char(c);
    } else if ((c & 0xC0) != 0x80) {
      out += '_';  // one per code point: UTF-8 continuation bytes (10xxxxxx) add nothing
    }
  }
  return out.empty() ? "layer" : out;
}

std::vector<ExrLayerChannels> exrChannelLayout(const LayerRegistry& registry) {
  std::vector<ExrLayerChannels> layout;
  layout.push_back({.composite = true, .layerId = 0, .channels = rgba("", ExrSampleType::kHalf)});
  std::set<std::string> used;
  for (const RegisteredLayer& l : registry.layers()) {
    if (!hasPixels(l)) continue;
    const std::string base = exrLayerName(l.description.name);
    std::string prefix = base;
    for (int n = 2; !used.insert(prefix).second; ++n) prefix = base + "_" + std::to_string(n);
    layout.push_back({.composite = false, .layerId = l.id, .channels = channelsOf(l.description.content, prefix)});
  }
  return layout;
}

}  // namespace slabfarm
