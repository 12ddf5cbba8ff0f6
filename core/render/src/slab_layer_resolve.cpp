// The resolve step of a slab: stored layers to pixel rows (see slab_layer_resolve.h).
#include "slab_layer_resolve.h"

#include <chrono>
#include <cstring>

#include "layer_element.h"
#include "parallel_for.h"
#include "resolved_pixel.h"
#include "slabfarm/first_failure.h"

namespace slabfarm {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class StoredLayerResolve {
 public:
  StoredLayerResolve(const SlabContext& context, const SlabPlan& plan, SlabBuffers& buffers)
      : c_(context), plan_(plan), b_(buffers), layers_(context.registry.layers()),
        converted_(layers_.size()), floats_(layers_.size(), nullptr) {}

  Status run(std::vector<double>& secondsPerLayer) {
    convertToFloats();
    const size_t planes = b_.pixels.size(), outRows = plan_.outRows;
    std::vector<double> rowSeconds(planes * outRows, 0.0);
    FirstFailure failures;
    parallelFor(planes * outRows, plan_.threads, [&](size_t item, unsigned) {
      if (failures.skip(item)) return;
      const auto ts = std::chrono::steady_clock::now();
      Status st = resolveRow(item / outRows, plan_.y0 + uint32_t(item % outRows));
      if (!st.isOk()) return failures.fail(item, std::move(st));
      rowSeconds[item] = secondsSince(ts);
    });
    if (Status st = failures.status(); !st.isOk()) return st;
    for (size_t item = 0; item < planes * outRows; ++item)
      if (item / outRows < layers_.size()) secondsPerLayer[item / outRows] += rowSeconds[item];
    return Status::ok();
  }

 private:
  // Every stored layer the rules read as a, r, g, b floats: the storage itself, or a converted
  // copy (other element types; straight alpha premultiplied).
  void convertToFloats();
  // Pixel row y of plane li (a layer, or the composite), when it is resolved from storage.
  Status resolveRow(size_t li, uint32_t y);

  const SlabContext& c_;
  const SlabPlan& plan_;
  SlabBuffers& b_;
  const std::vector<RegisteredLayer>& layers_;
  std::vector<std::vector<float>> converted_;  // by registry index
  std::vector<const float*> floats_;           // by registry index
};

void StoredLayerResolve::convertToFloats() {
  const LayerPlan& lp = c_.layers;
  std::vector<size_t> toConvert;
  for (size_t li = 0; li < layers_.size(); ++li) {
    if (!lp.stored[li] || !lp.written[li] || lp.resolveRule[li] == LayerResolve::kMaskShare) continue;
    if (layers_[li].description.dataType == LayerDataType::kArgbReal && !straightAlpha(layers_[li]))
      floats_[li] = reinterpret_cast<const float*>(b_.storage.layerBytes(li).data());
    else
      toConvert.push_back(li);
  }
  parallelFor(toConvert.size(), plan_.threads, [&](size_t k, unsigned) {
    const size_t li = toConvert[k];
    const size_t count = size_t(plan_.subW) * plan_.rows;
    converted_[li].resize(count * 4);
    const uint8_t* e = b_.storage.layerBytes(li).data();
    const bool premultiply = straightAlpha(layers_[li]);
    for (size_t i = 0; i < count; ++i) {
      float* argb = &converted_[li][i * 4];
      elementToArgb(layers_[li], e + i * layers_[li].elementBytes, argb);
      if (premultiply)
        for (int c = 1; c < 4; ++c) argb[c] *= argb[0];
    }
  });
  for (const size_t li : toConvert) floats_[li] = converted_[li].data();
}

Status StoredLayerResolve::resolveRow(size_t li, uint32_t y) {
  const LayerPlan& lp = c_.layers;
  const bool composite = li == b_.compositePlane();
  if (composite ? lp.directComposite : !lp.stored[li] || b_.pixels[li].empty()) return Status::ok();
  const uint32_t W = plan_.W;
  float* out = &b_.pixels[li][size_t(y - plan_.y0) * W * 4];
  const bool opaque = composite || opaqueLayer(lp.resolveRule[li], layers_[li].description.content);
  if (!composite && !b_.anyWritten[li]) {
    // Never written in this slab: every sub-pixel holds the default, so does every pixel.
    float def[4];
    std::memcpy(def, layers_[li].description.defaultValue.data(), sizeof def);
    for (uint32_t x = 0; x < W; ++x) storeResolvedPixel(def, opaque, out + 4 * x);
  } else if (!composite && lp.resolveRule[li] != LayerResolve::kFilter) {
    for (uint32_t x = 0; x < W; ++x) {
      float argb[4];
      resolveOwnSubpixels(lp.resolveRule[li], floats_[li], b_.storage, li, plan_.S, x, y, argb);
      if (straightAlpha(layers_[li])) unpremultiply(argb);
      storeResolvedPixel(argb, opaque, out + 4 * x);
    }
  } else {
    SubpixelSlab slab;
    slab.data = composite ? b_.finalColour.data() : floats_[li];
    slab.channels = 4;
    slab.firstRow = int(plan_.firstRow);
    slab.rows = int(plan_.rows);
    if (Status st = c_.colourResolver.resolve(slab, int(y), int(y) + 1, out); !st.isOk()) return st;
    const bool divide = !composite && straightAlpha(layers_[li]);
    for (uint32_t x = 0; x < W; ++x) {
      float argb[4] = {out[4 * x], out[4 * x + 1], out[4 * x + 2], out[4 * x + 3]};
      if (divide) unpremultiply(argb);
      storeResolvedPixel(argb, opaque, out + 4 * x);
    }
  }
  return Status::ok();
}

}  // namespace

Status resolveStoredLayers(const SlabContext& context, const SlabPlan& plan, SlabBuffers& buffers,
                           std::vector<double>& secondsPerLayer) {
  return StoredLayerResolve(context, plan, buffers).run(secondsPerLayer);
}

}  // namespace slabfarm
