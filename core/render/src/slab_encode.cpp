// The encode step of a slab: pixel planes to PSD channel rows (see slab_encode.h).
#include "slab_encode.h"

#include "parallel_for.h"
#include "slabfarm/first_failure.h"
#include "slabfarm/layer_encoding.h"

namespace slabfarm {
namespace {

// Plane li's rows, encoded into `out`.
Status encodePlane(const SlabContext& c, const SlabPlan& plan, LayerContent content, std::vector<float>& pixels,
                   EncodedLayerChannels& out) {
  const RenderSettings& rs = c.settings;
  float* px = pixels.data();
  if (rs.depth != 32 && isDataContent(content) && content != LayerContent::kPixelMask) {
    for (uint32_t y = 0; y < plan.outRows; ++y)
      if (Status s = makeDataRowVisible(content, px + size_t(y) * plan.W * 4, plan.W); !s.isOk()) return s;
  }
  LayerEncodeFormat format;
  format.depth = rs.depth;
  format.transfer = contentTransfer(content, rs.transfer);
  format.compression = c.compression;
  Result<EncodedLayerChannels> enc = encodeLayerRows(px, int(plan.W), int(plan.y0), int(plan.y1), format);
  if (!enc.ok()) return enc.status();
  out = std::move(enc).value();
  return Status::ok();
}

}  // namespace

Status encodeSlabLayers(const SlabContext& context, const SlabPlan& plan, SlabBuffers& buffers, SlabResult& result) {
  const auto& layers = context.registry.layers();
  result.layers.resize(layers.size());
  FirstFailure failures;
  parallelFor(buffers.pixels.size(), plan.threads, [&](size_t li, unsigned) {
    if (buffers.pixels[li].empty() || failures.skip(li)) return;
    const bool composite = li == buffers.compositePlane();
    const LayerContent content = composite ? LayerContent::kShadeColor : layers[li].description.content;
    EncodedLayerChannels& out = composite ? result.composite : result.layers[li];
    if (Status st = encodePlane(context, plan, content, buffers.pixels[li], out); !st.isOk())
      return failures.fail(li, std::move(st));
    std::vector<float>().swap(buffers.pixels[li]);
  });
  return failures.status();
}

}  // namespace slabfarm
