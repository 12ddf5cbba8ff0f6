// The per-pixel trace of a slab: trace, store or resolve while the pixel is at hand (see
// slab_trace.h).
#include "slab_trace.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <span>

#include "parallel_for.h"
#include "resolved_pixel.h"
#include "standard_layers.h"

namespace slabfarm {
namespace {

// The per-pixel resolve of a layer whose sub-pixels are not stored: the pixel's own S x S
// sub-pixels, accumulated while they are traced.
struct PixelAccumulator {
  std::vector<RangeContents> subpixel;  // per pass range: this sub-pixel's contents
  std::vector<RangeContents> sums;      // per pass range: summed over the pixel's sub-pixels
  std::vector<float> ids;               // S*S per layer (majority layers)
  std::vector<int> mostBits;            // per layer (mask-share layers)
  void reset(size_t ranges, size_t layers, uint32_t n) {
    subpixel.resize(ranges);
    sums.assign(ranges, RangeContents{});
    ids.resize(layers * n);
    mostBits.assign(layers, 0);
  }
};

// One worker's state besides its TraceScratch.
struct PixelWorker {
  PixelAccumulator acc;
  std::vector<char> touched;  // by registry index: a stored element differs from the default
};

class PerPixelTrace {
 public:
  PerPixelTrace(const SlabContext& context, const SlabPlan& plan, SlabBuffers& buffers)
      : c_(context), plan_(plan), b_(buffers), layers_(context.registry.layers()), tracer_(context.frame) {
    // The layers each sub-pixel feeds, by how (so the per-sub-pixel loop does no dispatch).
    const LayerPlan& lp = c_.layers;
    for (size_t li = 0; li < layers_.size(); ++li) {
      if (!lp.written[li]) continue;
      if (lp.stored[li]) storedLayers_.push_back(li);
      else if (lp.resolveRule[li] == LayerResolve::kMajority) majorityLayers_.push_back(li);
      else if (lp.resolveRule[li] == LayerResolve::kMaskShare) maskShareLayers_.push_back(li);
    }
  }

  void run(TraceWorkers& workers) {
    std::vector<PixelWorker> state(plan_.threads);
    for (PixelWorker& w : state) w.touched.assign(layers_.size(), 0);
    parallelFor(plan_.traceItems(), plan_.threads, [&](size_t item, unsigned worker) {
      traceItem(item, workers.scratch(worker), state[worker]);
    });
    for (const PixelWorker& w : state)
      for (size_t li = 0; li < layers_.size(); ++li) b_.anyWritten[li] |= w.touched[li];
  }

 private:
  void traceItem(size_t item, TraceScratch& s, PixelWorker& w) const;
  // One group's contents for every pass range into acc.subpixel (and, in own rows, added to
  // acc.sums once for each of its `lanes`).
  void rangeContentsOf(std::span<const PassShade> passes, bool own, uint32_t lanes, PixelAccumulator& acc) const;
  // The stored layers' elements of the group's sub-pixels.
  void storeSubpixels(uint32_t px, uint32_t py, const LaneGroup& g, const PixelAccumulator& acc,
                      std::vector<char>& touched) const;
  // The pixel's layers resolved from its own sub-pixels, into the slab's pixel rows.
  void resolvePixel(uint32_t px, uint32_t py, const PixelAccumulator& acc, Vec3 shadeSum) const;

  const SlabContext& c_;
  const SlabPlan& plan_;
  SlabBuffers& b_;
  const std::vector<RegisteredLayer>& layers_;
  const SubpixelTracer tracer_;
  std::vector<size_t> storedLayers_, majorityLayers_, maskShareLayers_;
};

void PerPixelTrace::traceItem(size_t item, TraceScratch& s, PixelWorker& w) const {
  const LayerPlan& lp = c_.layers;
  const uint32_t S = plan_.S, n = plan_.n;
  const uint32_t py = plan_.itemRow(item);
  const bool own = plan_.ownRow(py);  // guard-band pixels only feed stored layers
  PixelAccumulator& acc = w.acc;
  for (uint32_t px = plan_.itemFirstPixel(item), px1 = plan_.itemEndPixel(item); px < px1; ++px) {
    tracer_.tracePixel(px, py, s);
    acc.reset(lp.ranges.size(), layers_.size(), n);
    Vec3 shadeSum{0, 0, 0};
    uint64_t maskFacet = 0, facetMask = 0;
    // One step per group of lanes sharing a shading (every lane alone under subpixel shading,
    // so its sums run exactly as one sub-pixel after the other).
    for (const LaneGroup& g : s.groups) {
      const std::span<const PassShade> passes = s.lanePasses(g.lead);
      // Pixel mask: the sub-pixels of this pixel whose first surface is the same facet.
      const uint64_t facet = !passes.empty() && passes[0].hit ? passes[0].facet : 0;
      if (facet != maskFacet) {  // most pixels show one facet: compute each mask once
        maskFacet = facet;
        facetMask = facetMaskOf(s, n, facet);
      }
      rangeContentsOf(passes, own, g.count, acc);
      storeSubpixels(px, py, g, acc, w.touched);
      Vec3 shade{0, 0, 0};
      for (const PassShade& p : passes) shade = shade + p.shade * p.weight;
      if (own) {
        for (const size_t li : maskShareLayers_)
          acc.mostBits[li] =
              std::max(acc.mostBits[li], std::popcount(pixelMaskElement(acc.subpixel[lp.rangeOf[li]], facetMask)));
        if (lp.directComposite) shadeSum = shadeSum + (g.count == 1 ? shade : shade * float(g.count));
      }
      for (uint64_t bits = g.lanes; bits; bits &= bits - 1) {
        const uint32_t i = uint32_t(std::countr_zero(bits));
        if (own)
          for (const size_t li : majorityLayers_) acc.ids[li * n + i] = float(acc.subpixel[lp.rangeOf[li]].groupId);
        if (!lp.directComposite) {
          const uint32_t sx = px * S + i % S;
          const int64_t sy = int64_t(py) * S + i / S;
          float* fc = &b_.finalColour[(size_t(sy - plan_.firstRow) * plan_.subW + sx) * 4];
          fc[0] = 1;
          fc[1] = shade.x;
          fc[2] = shade.y;
          fc[3] = shade.z;
        }
      }
    }
    if (own) resolvePixel(px, py, acc, shadeSum);
  }
}

void PerPixelTrace::rangeContentsOf(std::span<const PassShade> passes, bool own, uint32_t lanes,
                                    PixelAccumulator& acc) const {
  const LayerPlan& lp = c_.layers;
  auto addToSums = [&](size_t r) {
    if (!own) return;
    if (lanes == 1) acc.sums[r] += acc.subpixel[r];
    else acc.sums[r] += scaledContents(acc.subpixel[r], float(lanes));
  };
  // Most sub-pixels have a single pass: every range holding pass 1 then sees the same contents
  // and the others see none, so compute them once.
  int firstWithPassOne = -1;
  for (size_t r = 0; r < lp.ranges.size(); ++r) {
    RangeContents& c = acc.subpixel[r];
    if (passes.size() <= 1) {
      if (!lp.passOneIn[r]) {
        c = RangeContents{};
        continue;
      }
      if (firstWithPassOne >= 0) {
        c = acc.subpixel[size_t(firstWithPassOne)];
        addToSums(r);
        continue;
      }
      firstWithPassOne = int(r);
    }
    c = rangeContents(passes, lp.ranges[r].first, lp.ranges[r].second);
    addToSums(r);
  }
}

void PerPixelTrace::storeSubpixels(uint32_t px, uint32_t py, const LaneGroup& g, const PixelAccumulator& acc,
                                   std::vector<char>& touched) const {
  const uint32_t S = plan_.S;
  for (const size_t li : storedLayers_) {
    float argb[4];
    standardLayerArgb(layers_[li].description.content, acc.subpixel[c_.layers.rangeOf[li]], 1, argb);
    if (std::memcmp(argb, layers_[li].description.defaultValue.data(), sizeof argb) == 0) continue;
    touched[li] = 1;
    for (uint64_t bits = g.lanes; bits; bits &= bits - 1) {
      const uint32_t i = uint32_t(std::countr_zero(bits));
      std::memcpy(b_.storage.element(li, px * S + i % S, int64_t(py) * S + i / S), argb, sizeof argb);
    }
  }
}

void PerPixelTrace::resolvePixel(uint32_t px, uint32_t py, const PixelAccumulator& acc, Vec3 shadeSum) const {
  const LayerPlan& lp = c_.layers;
  const uint32_t n = plan_.n;
  const size_t at = (size_t(py - plan_.y0) * plan_.W + px) * 4;
  for (size_t li = 0; li < layers_.size(); ++li) {
    if (lp.stored[li] || !lp.written[li]) continue;
    float argb[4] = {0, 0, 0, 0};
    switch (lp.resolveRule[li]) {
      case LayerResolve::kFilter:
      case LayerResolve::kBox:
        standardLayerArgb(layers_[li].description.content, acc.sums[lp.rangeOf[li]], float(n), argb);
        for (float& v : argb) v /= float(n);
        break;
      case LayerResolve::kMajority: {
        const float id = majority(&acc.ids[li * n], n);
        argb[0] = id > 0 ? 1.0f : 0.0f;
        argb[1] = id;
        break;
      }
      case LayerResolve::kMaskShare:
        argb[0] = 1;
        argb[1] = argb[2] = argb[3] = float(acc.mostBits[li]) / float(n);
        break;
    }
    storeResolvedPixel(argb, opaqueLayer(lp.resolveRule[li], layers_[li].description.content), &b_.pixels[li][at]);
  }
  if (lp.directComposite) {
    const float argb[4] = {1, shadeSum.x / float(n), shadeSum.y / float(n), shadeSum.z / float(n)};
    storeResolvedPixel(argb, true, &b_.pixels[b_.compositePlane()][at]);
  }
}

}  // namespace

void traceSlabPerPixel(const SlabContext& context, const SlabPlan& plan, SlabBuffers& buffers,
                       TraceWorkers& workers) {
  PerPixelTrace(context, plan, buffers).run(workers);
}

}  // namespace slabfarm
