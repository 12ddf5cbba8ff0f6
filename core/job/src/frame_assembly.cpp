// assembleFrame: slab results -> PsdDocument (slabfarm/frame_assembly.h).
#include <algorithm>
#include <map>

#include "slabfarm/frame_assembly.h"

#include "slabfarm/composite_blend.h"
#include "slabfarm/icc_profile.h"

namespace slabfarm {
namespace {

// Sorted by their first row, the slabs must tile [0, height), each with a result per layer.
Status checkTiling(const LayerRegistry& registry, const RenderSettings& settings, std::vector<SlabResult>& slabs) {
  std::sort(slabs.begin(), slabs.end(), [](const SlabResult& a, const SlabResult& b) { return a.y0 < b.y0; });
  uint32_t next = 0;
  for (const SlabResult& s : slabs) {
    if (s.y0 != next || s.y1 <= s.y0)
      return Status::invalidArgument("frame " + std::to_string(s.frame) + ": slab rows [" + std::to_string(s.y0) + ", " +
                                     std::to_string(s.y1) + ") do not continue at row " + std::to_string(next));
    if (s.layers.size() != registry.layers().size())
      return Status::invalidArgument("frame " + std::to_string(s.frame) + ": slab [" + std::to_string(s.y0) + ", " +
                                     std::to_string(s.y1) + ") has " + std::to_string(s.layers.size()) +
                                     " layers, the frame " + std::to_string(registry.layers().size()));
    next = s.y1;
  }
  if (next != settings.height)
    return Status::invalidArgument("frame: slabs cover rows [0, " + std::to_string(next) + ") of " +
                                   std::to_string(settings.height));
  return Status::ok();
}

// Registry layer `li` (written: LFLAG_LAYER) as a PSD layer: its pixels from the Proc phase
// (a whole-canvas piece), from the slabs (one piece per slab, top first), or none (a group, a
// layer without pixel data). The rows are moved out.
Result<PsdLayer> psdLayerOf(const RegisteredLayer& l, size_t li, const RenderSettings& settings,
                            std::vector<SlabResult>& slabs, std::vector<EncodedLayerChannels>& processed) {
  const PixelRect canvas{0, 0, int32_t(settings.width), int32_t(settings.height)};
  PsdLayer p;
  p.name = l.description.name;
  p.blendKey = l.description.blendKey;
  p.hidden = (l.description.flags & kLayerFlagHidden) != 0;
  p.id = l.id;
  if (l.description.flags & kLayerFlagProcess) {
    if (li >= processed.size() || processed[li].red.rowLengths.size() != settings.height)
      return Status::invalidArgument("layer '" + l.description.name + "': the Proc phase gave it no pixels");
    p.rect = canvas;
    std::vector<EncodedLayerChannels> whole;
    whole.push_back(std::move(processed[li]));
    p.channels = assembleEncodedChannels(std::move(whole));
  } else if (l.elementBytes > 0 && !l.isParent) {
    p.rect = canvas;
    std::vector<EncodedLayerChannels> pieces;
    pieces.reserve(slabs.size());
    for (SlabResult& s : slabs) pieces.push_back(std::move(s.layers[li]));
    p.channels = assembleEncodedChannels(std::move(pieces));
  }
  return p;
}

// The written layers as the document's tree: a layer that others name as parent becomes a
// group holding them. Children before parents are impossible (a parent exists when its child
// is created), so walking backwards moves every finished subtree into its parent.
std::vector<PsdLayer> layerTree(const LayerRegistry& registry, std::vector<PsdLayer> built, const std::vector<char>& written) {
  const auto& layers = registry.layers();
  std::map<uint32_t, std::vector<PsdLayer>> children;  // parent id -> its children, in order
  std::vector<PsdLayer> top;
  for (size_t li = layers.size(); li-- > 0;) {
    if (!written[li]) continue;
    const RegisteredLayer& l = layers[li];
    if (l.isParent) {
      std::vector<PsdLayer> kids = std::move(children[l.id]);
      std::reverse(kids.begin(), kids.end());
      PsdLayer g = PsdLayer::group(built[li].name, std::move(kids),
                                   l.description.blendKey == kBlendNormal ? kBlendPassThrough : l.description.blendKey);
      g.hidden = built[li].hidden;
      g.id = l.id;
      built[li] = std::move(g);
    }
    const long parent = l.description.parentId ? registry.indexOf(l.description.parentId) : -1;
    if (parent >= 0 && written[size_t(parent)]) children[l.description.parentId].push_back(std::move(built[li]));
    else top.push_back(std::move(built[li]));
  }
  std::reverse(top.begin(), top.end());
  return top;
}

// The visible layers the render's final image does not contain, bottom first: layers of custom
// content (the Proc phase's, shaders' own) that are shown, inside shown groups. Standard
// contents are the final image's terms (docs/psd-output.md, "Composite"). Groups blend as
// pass-through whatever their key: the standard shader's groups are pass-through.
void layersOverTheImage(const LayerRegistry& registry, const std::vector<PsdLayer>& level,
                        std::vector<const PsdLayer*>& out) {
  for (const PsdLayer& l : level) {
    if (l.hidden) continue;
    if (l.isGroup) {
      layersOverTheImage(registry, l.children, out);
      continue;
    }
    const RegisteredLayer* r = registry.find(l.id);
    if (r != nullptr && r->description.content == LayerContent::kCustom && !l.rect.empty()) out.push_back(&l);
  }
}

}  // namespace

Result<PsdDocument> assembleFrame(const LayerRegistry& registry, const RenderSettings& settings,
                                  std::vector<SlabResult> slabs, std::vector<EncodedLayerChannels> processed) {
  if (Status st = checkTiling(registry, settings, slabs); !st.isOk()) return st;
  PsdDocument doc;
  doc.width = settings.width;
  doc.height = settings.height;
  doc.depth = settings.depth;
  doc.compositeHasAlpha = false;
  const bool srgb = documentTransfer(settings) == LayerTransfer::kSrgb;
  Result<std::vector<uint8_t>> icc = iccProfile(srgb ? IccEncoding::kSrgb : IccEncoding::kLinearSrgb);
  if (!icc.ok()) return icc.status();
  doc.iccProfile = std::move(icc).value();
  // Layers in creation order.
  const auto& layers = registry.layers();
  std::vector<PsdLayer> built(layers.size());
  std::vector<char> written(layers.size(), 0);
  for (size_t li = 0; li < layers.size(); ++li) {
    if (!(layers[li].description.flags & kLayerFlagLayer)) continue;
    Result<PsdLayer> p = psdLayerOf(layers[li], li, settings, slabs, processed);
    if (!p.ok()) return p.status();
    built[li] = std::move(p).value();
    written[li] = 1;
  }
  doc.layers = layerTree(registry, std::move(built), written);
  std::vector<EncodedLayerChannels> composite;
  composite.reserve(slabs.size());
  for (SlabResult& s : slabs) composite.push_back(std::move(s.composite));
  doc.composite = assembleEncodedChannels(std::move(composite));
  // The composite is what the file shows: the final image with the visible layers above it.
  std::vector<const PsdLayer*> over;
  layersOverTheImage(registry, doc.layers, over);
  if (!over.empty()) {
    const auto& blocks = doc.composite.red.encodedBlocks();
    const PsdCompression compression = blocks.empty() ? PsdCompression::kRle : blocks.front().compression;
    if (Status st = blendOntoComposite(doc, over, compression); !st.isOk()) return st.withContext("frame composite");
  }
  return doc;
}

}  // namespace slabfarm
