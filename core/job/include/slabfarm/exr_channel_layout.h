// ExrChannelLayout: which channels a frame's multi-layer OpenEXR holds, named and typed, and
// where each one's samples come from in the frame's (32-bit) PSD document — the naming rules
// of docs/exr-output.md in one place, apart from the file writing (exr_writer.h).
//
// The composite comes first as the unprefixed R, G, B, A (half); then every written layer with
// pixels, in creation order, as `<layer>.<channel>`: colour contents R, G, B, A (half), the
// standard data contents their own float channels (Coverage.A, Group_ID.id, UV.U/V/natural,
// Motion_Blur.X/Y, Pixel_Mask.R/G/B/A), custom (shader) layers R, G, B, A (float). Groups are not
// in the names (a layer keeps its own name); hidden layers are included. Two layers whose safe
// names (exrLayerName) agree get "_2", "_3", ... after the later ones, in creation order.
// Plain data; the functions are pure.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "slabfarm/layer_registry.h"

namespace slabfarm {

enum class ExrSampleType { kHalf, kFloat };

// Which of a PSD record's four channels a sample comes from.
enum class PsdComponent { kRed, kGreen, kBlue, kAlpha };

struct ExrChannel {
  std::string name;  // the full channel name: "R", "Diffuse.R", "Coverage.A"
  PsdComponent component = PsdComponent::kRed;
  ExrSampleType type = ExrSampleType::kHalf;
};

// One source of channels: the document's composite, or the PSD layer with id `layerId`.
struct ExrLayerChannels {
  bool composite = false;
  uint32_t layerId = 0;  // PsdLayer::id (the registry id); unused for the composite
  std::vector<ExrChannel> channels;
};

// The composite's channels, then each written layer's, in creation order. Layers without pixels
// (groups, layers whose data is not written) have none and are left out.
std::vector<ExrLayerChannels> exrChannelLayout(const LayerRegistry& registry);

// A layer name as an EXR layer prefix: ASCII letters, digits, '_' and '-' kept, every other code
// point (the '.' that separates layer from channel, spaces, non-ASCII) one '_'; empty -> "layer".
std::string exrLayerName(std::string_view utf8Name);

}  // namespace slabfarm
