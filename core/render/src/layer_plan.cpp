// LayerPlan: the per-job choice of storage, resolve rules and shader mode (see layer_plan.h).
#include "layer_plan.h"

#include <algorithm>

#include "slabfarm/slab_result.h"
#include "subpixel_tracer.h"

namespace slabfarm {
namespace {

constexpr size_t kSlabMemoryBudget = size_t(64) << 20;  // stored sub-pixels of one slab
constexpr uint32_t kMaxAutoSlabRows = 64;

bool isProcessLayer(const RegisteredLayer& l) { return (l.description.flags & kLayerFlagProcess) != 0; }

}  // namespace

bool LayerPlan::anyStored() const {
  return !directComposite || std::any_of(stored.begin(), stored.end(), [](char s) { return s != 0; });
}

LayerPlan planLayers(const LayerRegistry& registry, const std::vector<std::unique_ptr<LayerShader>>& shaders,
                     const PixelFilter& filter) {
  LayerPlan m;
  const auto& layers = registry.layers();
  for (const auto& shader : shaders) {
    m.shaderMode = m.shaderMode || shader->fills() || shader->slabs();
    if (shader->fills()) m.fillShaders.push_back(shader.get());
  }
  for (const RegisteredLayer& l : layers) {
    const LayerDescription& d = l.description;
    m.resolveRule.push_back(standardLayerResolve(d.content));
    m.written.push_back(slabCarriesLayer(l) ? 1 : 0);
    // The per-pixel path fills standard contents stored as floats only (and the pixel mask).
    if (l.elementBytes > 0 && !isProcessLayer(l) &&
        (d.content == LayerContent::kCustom ||
         (d.dataType != LayerDataType::kArgbReal && d.content != LayerContent::kPixelMask)))
      m.shaderMode = true;
  }
  // A box filter of one pixel reads exactly the pixel's own sub-pixels: every layer is then
  // resolved while its pixel is traced, and no sub-pixel is stored (docs/rendering.md) — unless
  // shaders take part, which need every layer's sub-pixels (docs/shader-api.md).
  const bool boxOfOnePixel = filter.kind() == PixelFilterKind::kBox && filter.width() == 1.0f;
  m.directComposite = boxOfOnePixel && !m.shaderMode;
  for (size_t li = 0; li < layers.size(); ++li) {
    m.stored.push_back(m.shaderMode ? layers[li].elementBytes > 0 && !isProcessLayer(layers[li])
                                    : m.written[li] && m.resolveRule[li] == LayerResolve::kFilter && !boxOfOnePixel);
  }
  for (const RegisteredLayer& l : layers) {
    const std::pair<int32_t, int32_t> r{l.description.passFirst, l.description.passLast};
    auto it = std::find(m.ranges.begin(), m.ranges.end(), r);
    if (it == m.ranges.end()) it = m.ranges.insert(m.ranges.end(), r);
    m.rangeOf.push_back(uint32_t(it - m.ranges.begin()));
  }
  for (const auto& r : m.ranges) m.passOneIn.push_back(passInRange(r.first, r.second, 1) ? 1 : 0);
  return m;
}

size_t storedBytesPerPixelRow(const RenderSettings& settings, const LayerPlan& plan, const LayerRegistry& registry) {
  const size_t subW = size_t(settings.width) * uint32_t(settings.subpixels);
  size_t perSubpixelRow = plan.directComposite ? 0 : subW * 16;
  if (plan.shaderMode) perSubpixelRow += subW * 2 * sizeof(PassShade);  // the slab's passes
  for (size_t li = 0; li < plan.stored.size(); ++li)
    if (plan.stored[li]) perSubpixelRow += subW * registry.layers()[li].elementBytes;
  return perSubpixelRow * uint32_t(settings.subpixels);
}

uint32_t chooseSlabRows(const RenderSettings& settings, const LayerPlan& plan, const LayerRegistry& registry) {
  if (settings.slabRows > 0) return std::min(settings.slabRows, settings.height);
  // Stored sub-pixels of a slab within the budget (so they stay in the CPU's last-level
  // cache), and at most kMaxAutoSlabRows rows so that progress moves.
  const size_t perPixelRow = std::max<size_t>(storedBytesPerPixelRow(settings, plan, registry), 1);
  return uint32_t(std::clamp<size_t>(kSlabMemoryBudget / perPixelRow, 1,
                                     std::min<size_t>(kMaxAutoSlabRows, settings.height)));
}

}  // namespace slabfarm
