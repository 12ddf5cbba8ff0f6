// FrameRenderer: per-frame state, the slab loop (trace -> layer storage -> resolve -> encode).
#include "slabfarm/frame_renderer.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>

#include <atomic>
#include <filesystem>

#include "camera_rays.h"
#include "embree_device.h"
#include "layer_element.h"
#include "layer_fill.h"
#include "parallel_for.h"
#include "ray_scene.h"
#include "slabfarm/slab_layer_storage.h"
#include "slabfarm/slab_layer_access.h"
#include "slabfarm/shader_set.h"
#include "slabfarm/slab_resolve.h"
#include "standard_layers.h"
#include "subpixel_tracer.h"
#include "slabfarm/texture_sampler.h"

namespace slabfarm {
namespace {

constexpr size_t kSlabMemoryBudget = size_t(64) << 20;  // stored sub-pixels of one slab
constexpr uint32_t kMaxAutoSlabRows = 64;
constexpr uint32_t kPixelsPerItem = 32;                  // trace work item: a run of pixels

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A resolved value with -0 turned into +0, so that "never written" and "written as zeros"
// give the same bytes.
inline float canonical(float v) { return v + 0.0f; }

}  // namespace

Result<std::string> rayTracingIsa(uint32_t threads) {
  EmbreeDeviceOptions options;
  options.threads = threads;
  Result<std::shared_ptr<EmbreeDevice>> device = EmbreeDevice::process(options);
  if (!device.ok()) return device.status();
  return device.value()->isa();
}




struct FrameRenderer::Impl {
  Scene scene;
  RenderSettings settings;
  uint32_t cameraIndex = 0;
  std::shared_ptr<EmbreeDevice> device;
  std::unique_ptr<RayScene> rays;
  std::unique_ptr<TextureSampler> textures;
  std::unique_ptr<ShaderSet> shaderSet;  // the job's shaders and their layers
  const LayerRegistry* registryPtr = nullptr;  // shaderSet's
  const LayerRegistry& registry() const { return *registryPtr; }
  std::vector<LayerResolve> resolveRule;  // by registry index
  std::vector<char> stored;               // by registry index: sub-pixels kept in the slab
  std::vector<char> written;              // by registry index: pixels rendered into the PSD
  // Shaders take part in the slab (FillLayers, SlabLayers, or layers the per-pixel path
  // cannot fill): every layer is stored and the passes run one after another over the slab.
  bool shaderMode = false;
  std::unique_ptr<LayerFill> fill;
  std::string psdPath;                    // shaderFullPSDName
  std::vector<std::pair<int32_t, int32_t>> ranges;  // the layers' distinct pass ranges
  std::vector<uint32_t> rangeOf;          // by registry index: index into ranges
  std::vector<char> passOneIn;            // by range: whether it holds pass 1
  bool directComposite = false;           // the final colour is resolved per pixel too
  SlabResolver colourResolver = SlabResolver::create(PixelFilter(), 1, 1, 1).value();
  PsdCompression compression = PsdCompression::kRle;
  uint32_t slabRows = 1;
  int32_t frame = 0;
  FrameContext context;
  std::vector<RecordedRay>* sink = nullptr;
  std::mutex sinkMutex;
  std::vector<std::string> warnings;

  Status setFrame(int32_t f);
  Result<SlabResult> renderSlab(uint32_t y0, uint32_t y1);
  // After a slab's tracing: the threads' ray counts into stats, recorded rays into the sink, and
  // any error Embree reported.
  Status finishTrace(const std::vector<TraceScratch>& scratch, std::vector<std::vector<RecordedRay>>& recorded,
                     RenderStatistics& stats, uint32_t y0, uint32_t y1);
  // Shader mode's trace of a slab: every sub-pixel traced, then pass by pass SlabLayers(start),
  // the standard layers and FillLayers per sub-pixel, the composite, SlabLayers(end).
  Status traceWithShaders(uint32_t y0, uint32_t y1, uint32_t pyBegin, uint32_t pyEnd, int64_t firstRow,
                          uint32_t rows, SlabLayerStorage& storage, std::vector<float>& finalColour,
                          RenderStatistics& stats);
  Status callSlabShaders(uint32_t y0, uint32_t y1, int64_t firstRow, uint32_t rows, uint32_t pass,
                         bool start, SlabLayerStorage& storage);
};

Status FrameRenderer::Impl::setFrame(int32_t f) {
  const RenderSettings& rs = settings;
  const float open = static_cast<float>(double(f) / double(rs.fps));
  const float close = open + rs.shutter / rs.fps;
  RaySceneOptions options;
  options.shutterOpen = open;
  options.shutterClose = rs.shutter > 0 ? close : open;
  if (!rays) {
    Result<std::unique_ptr<RayScene>> r = RayScene::build(device, scene, options);
    if (!r.ok()) return r.status();
    rays = std::move(r).value();
  } else if (Status s = rays->setShutter(scene, options); !s.isOk()) {
    return s;
  }
  frame = f;
  FrameContext& c = context;
  c.scene = &scene;
  c.rays = rays.get();
  c.textures = textures.get();
  c.settings = &settings;
  Result<SampleSequence> seq = SampleSequence::create(rs.seed, f, rs.subpixels);
  if (!seq.ok()) return seq.status();
  c.samples = seq.value();
  c.shutterOpen = rs.shutter > 0;
  c.worldOpen = worldTransforms(scene, open);
  c.worldClose = c.shutterOpen ? worldTransforms(scene, close) : c.worldOpen;
  const Camera& cam = scene.cameras[cameraIndex];
  Result<CameraRays> co = CameraRays::make(cam, c.worldOpen[cam.node], rs.width, rs.height);
  if (!co.ok()) return co.status();
  Result<CameraRays> cc = CameraRays::make(cam, c.worldClose[cam.node], rs.width, rs.height);
  if (!cc.ok()) return cc.status();
  c.cameraOpen = co.value();
  c.cameraClose = cc.value();
  c.cameraMoves = false;
  for (int i = 0; i < 16; ++i) c.cameraMoves = c.cameraMoves || c.worldOpen[cam.node].m[i] != c.worldClose[cam.node].m[i];
  c.lightWorld.clear();
  for (const Light& l : scene.lights) c.lightWorld.push_back(c.worldOpen[l.node]);
  const float aspect = float(rs.width) / float(rs.height);
  c.orthographic = cam.projection == Projection::kOrthographic;
  c.shadeRecords = shaderMode;
  c.pixelFootprint = c.orthographic ? 2 * cam.ymag / float(rs.height)
                                    : 2 * std::tan(cam.verticalFov(aspect) / 2) / float(rs.height);
  return Status::ok();
}

// A resolved a, r, g, b value as the PSD layer's r, g, b, a: colour layers (and coverage,
// motion, pixel mask, the composite) are opaque by definition, so their alpha is exactly 1;
// -0 becomes +0 so that "never written" and "written as zeros" give the same bytes.
static void storeResolvedPixel(const float argb[4], bool opaque, float* rgba) {
  rgba[0] = canonical(argb[1]);
  rgba[1] = canonical(argb[2]);
  rgba[2] = canonical(argb[3]);
  rgba[3] = opaque ? 1.0f : canonical(argb[0]);
}

// The value most of the n ids hold (ties: the one seen first in scan order).
static float majority(const float* ids, uint32_t n) {
  bool uniform = true;
  for (uint32_t i = 1; i < n && uniform; ++i) uniform = ids[i] == ids[0];
  if (uniform) return ids[0];
  float best = ids[0];
  uint32_t bestCount = 0;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t c = 0;
    for (uint32_t j = 0; j < n; ++j) c += ids[j] == ids[i];
    if (c > bestCount) {
      bestCount = c;
      best = ids[i];
    }
  }
  return best;
}

static bool opaqueLayer(LayerResolve rule, LayerContent content) {
  if (content == LayerContent::kCustom) return false;  // a shader's own layer: its alpha is its own
  return rule == LayerResolve::kFilter || rule == LayerResolve::kMaskShare ||
         content == LayerContent::kCoverage || content == LayerContent::kMotionBlur;
}

// A shader's own layer holds straight colour with its alpha (a depth of 8 where a surface is,
// alpha 0 elsewhere): it is filtered premultiplied and divided by the filtered alpha, so an edge
// pixel keeps the value (8, at alpha 1/4) instead of a blend with the nothing beside it (2).
static bool straightAlpha(const RegisteredLayer& layer) { return layer.description.content == LayerContent::kCustom; }
static void unpremultiply(float argb[4]) {
  for (int c = 1; c < 4; ++c) argb[c] = argb[0] > 0 ? argb[c] / argb[0] : 0.0f;
}

// The sub-pixels of a pixel (bits, row-major inside it) whose first surface is `facet`.
static uint64_t facetMaskOf(const TraceScratch& s, uint32_t n, uint64_t facet) {
  uint64_t mask = 0;
  if (facet == 0) return 0;
  for (uint32_t j = 0; j < n; ++j)
    if (s.passCount[j] > 0 && s.passes[size_t(j) * s.stride].facet == facet) mask |= uint64_t(1) << j;
  return mask;
}

// A pixel of a stored layer resolved by the pixel's own sub-pixels (the rules other than the
// filter): `floats` holds the slab's sub-pixels as a, r, g, b (not used for the pixel mask,
// whose bits are read from `storage`).
static void resolveOwnSubpixels(LayerResolve rule, const float* floats, const SlabLayerStorage& storage,
                                size_t li, uint32_t S, uint32_t px, uint32_t py, float argb[4]) {
  const uint32_t n = S * S;
  const uint32_t subW = storage.width();
  auto at = [&](uint32_t i) {
    const int64_t sy = int64_t(py) * S + i / S;
    return floats + (size_t(sy - storage.firstRow()) * subW + px * S + i % S) * 4;
  };
  argb[0] = argb[1] = argb[2] = argb[3] = 0;
  switch (rule) {
    case LayerResolve::kFilter:
    case LayerResolve::kBox:
      for (uint32_t i = 0; i < n; ++i)
        for (int c = 0; c < 4; ++c) argb[c] += at(i)[c];
      for (int c = 0; c < 4; ++c) argb[c] /= float(n);
      return;
    case LayerResolve::kMajority: {
      float ids[64] = {};
      for (uint32_t i = 0; i < n; ++i) ids[i] = at(i)[1];
      const float id = majority(ids, n);
      argb[0] = id > 0 ? 1.0f : 0.0f;
      argb[1] = id;
      return;
    }
    case LayerResolve::kMaskShare: {
      int most = 0;
      for (uint32_t i = 0; i < n; ++i) {
        uint64_t bits;
        std::memcpy(&bits, storage.element(li, px * S + i % S, int64_t(py) * S + i / S), 8);
        most = std::max(most, std::popcount(bits));
      }
      argb[0] = 1;
      argb[1] = argb[2] = argb[3] = float(most) / float(n);
      return;
    }
  }
}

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

Result<SlabResult> FrameRenderer::Impl::renderSlab(uint32_t y0, uint32_t y1) {
  const RenderSettings& rs = settings;
  if (!(y0 < y1 && y1 <= rs.height))
    return Status::invalidArgument("slab rows [" + std::to_string(y0) + ", " + std::to_string(y1) +
                                   ") not inside the frame's " + std::to_string(rs.height) + " rows");
  const uint32_t S = static_cast<uint32_t>(rs.subpixels);
  const uint32_t W = rs.width;
  const uint32_t subW = W * S;
  const uint32_t n = S * S;
  const unsigned threads = resolveThreadCount(rs.threads);
  const auto& layers = registry().layers();
  const size_t layerCount = layers.size();
  // Layers resolved by the job's filter need their sub-pixels (and, for wide filters, a guard
  // band); the rest are resolved per pixel while tracing.
  bool anyStored = !directComposite;
  for (size_t li = 0; li < layerCount; ++li) anyStored = anyStored || stored[li];
  const SubpixelRowRange need = anyStored ? colourResolver.slabSubpixelRows(int(y0), int(y1))
                                          : SubpixelRowRange{int(y0 * S), int(y1 * S)};
  const uint32_t pyBegin = uint32_t(need.begin) / S;
  const uint32_t pyEnd = (uint32_t(need.end) + S - 1) / S;
  const int64_t firstRow = int64_t(pyBegin) * S;
  const uint32_t rows = (pyEnd - pyBegin) * S;
  const uint32_t outRows = y1 - y0;

  SlabResult result;
  result.frame = frame;
  result.y0 = y0;
  result.y1 = y1;
  RenderStatistics& stats = result.statistics;
  stats.resolveSecondsPerLayer.assign(layerCount, 0.0);

  // 1. Trace every pixel; fill the stored layers' sub-pixels and resolve the others.
  auto t0 = std::chrono::steady_clock::now();
  SlabLayerStorage storage(registry(), subW, firstRow, anyStored ? rows : 0, stored);
  const size_t planes = layerCount + 1;  // the last is the composite
  std::vector<std::vector<float>> pixels(planes);
  for (size_t li = 0; li < planes; ++li)
    if (li == layerCount || written[li]) pixels[li].assign(size_t(outRows) * W * 4, 0.0f);
  std::vector<float> finalColour(directComposite ? 0 : size_t(subW) * rows * 4, 0.0f);  // a, r, g, b
  std::vector<char> anyWritten(layerCount, 0);
  if (shaderMode) {
    if (Status st = traceWithShaders(y0, y1, pyBegin, pyEnd, firstRow, rows, storage, finalColour, stats); !st.isOk())
      return st;
    anyWritten.assign(layerCount, 1);
  } else {
  std::vector<TraceScratch> scratch(threads);
  std::vector<PixelAccumulator> accumulators(threads);
  std::vector<std::vector<RecordedRay>> recorded(sink ? threads : 0);
  for (unsigned t = 0; t < threads && sink; ++t) scratch[t].record = &recorded[t];
  std::vector<std::vector<char>> touched(threads, std::vector<char>(layerCount, 0));
  // The layers each sub-pixel feeds, by how (so the per-sub-pixel loop does no dispatch).
  std::vector<size_t> storedLayers, majorityLayers, maskShareLayers;
  for (size_t li = 0; li < layerCount; ++li) {
    if (!written[li]) continue;
    if (stored[li]) storedLayers.push_back(li);
    else if (resolveRule[li] == LayerResolve::kMajority) majorityLayers.push_back(li);
    else if (resolveRule[li] == LayerResolve::kMaskShare) maskShareLayers.push_back(li);
  }
  const SubpixelTracer tracer(context);
  const uint32_t chunks = (W + kPixelsPerItem - 1) / kPixelsPerItem;
  const size_t items = size_t(pyEnd - pyBegin) * chunks;
  parallelFor(items, threads, [&](size_t item, unsigned worker) {
    TraceScratch& s = scratch[worker];
    PixelAccumulator& acc = accumulators[worker];
    std::vector<char>& wrote = touched[worker];
    const uint32_t py = pyBegin + uint32_t(item / chunks);
    const bool own = py >= y0 && py < y1;  // guard-band pixels only feed stored layers
    const uint32_t px0 = uint32_t(item % chunks) * kPixelsPerItem;
    const uint32_t px1 = std::min(W, px0 + kPixelsPerItem);
    for (uint32_t px = px0; px < px1; ++px) {
      tracer.tracePixel(px, py, s);
      acc.reset(ranges.size(), layerCount, n);
      Vec3 shadeSum{0, 0, 0};
      uint64_t maskFacet = 0, facetMask = 0;
      for (uint32_t i = 0; i < n; ++i) {
        const std::span<const PassShade> passes(&s.passes[size_t(i) * s.stride], s.passCount[i]);
        // Pixel mask: the sub-pixels of this pixel whose first surface is the same facet.
        const uint64_t facet = !passes.empty() && passes[0].hit ? passes[0].facet : 0;
        if (facet != maskFacet) {  // most pixels show one facet: compute each mask once
          maskFacet = facet;
          facetMask = facetMaskOf(s, n, facet);
        }
        // Most sub-pixels have a single pass: every range holding pass 1 then sees the same
        // contents and the others see none, so compute them once.
        int firstWithPassOne = -1;
        for (size_t r = 0; r < ranges.size(); ++r) {
          RangeContents& c = acc.subpixel[r];
          if (passes.size() <= 1) {
            if (!passOneIn[r]) {
              c = RangeContents{};
              continue;
            }
            if (firstWithPassOne >= 0) {
              c = acc.subpixel[size_t(firstWithPassOne)];
              if (own) acc.sums[r] += c;
              continue;
            }
            firstWithPassOne = int(r);
          }
          c = rangeContents(passes, ranges[r].first, ranges[r].second);
          if (own) acc.sums[r] += c;
        }
        const uint32_t sx = px * S + i % S;
        const int64_t sy = int64_t(py) * S + i / S;
        for (const size_t li : storedLayers) {
          uint8_t* e = storage.element(li, sx, sy);
          float argb[4];
          standardLayerArgb(layers[li].description.content, acc.subpixel[rangeOf[li]], 1, argb);
          if (std::memcmp(argb, layers[li].description.defaultValue.data(), sizeof argb) != 0) {
            std::memcpy(e, argb, sizeof argb);
            wrote[li] = 1;
          }
        }
        if (own) {
          for (const size_t li : majorityLayers) acc.ids[li * n + i] = float(acc.subpixel[rangeOf[li]].groupId);
          for (const size_t li : maskShareLayers)
            acc.mostBits[li] = std::max(acc.mostBits[li], std::popcount(pixelMaskElement(acc.subpixel[rangeOf[li]], facetMask)));
        }
        Vec3 shade{0, 0, 0};
        for (const PassShade& p : passes) shade = shade + p.shade * p.weight;
        if (directComposite) {
          shadeSum = shadeSum + shade;
        } else {
          float* fc = &finalColour[(size_t(sy - firstRow) * subW + sx) * 4];
          fc[0] = 1;
          fc[1] = shade.x;
          fc[2] = shade.y;
          fc[3] = shade.z;
        }
      }
      if (!own) continue;
      const size_t at = (size_t(py - y0) * W + px) * 4;
      for (size_t li = 0; li < layerCount; ++li) {
        if (stored[li] || !written[li]) continue;
        float argb[4] = {0, 0, 0, 0};
        switch (resolveRule[li]) {
          case LayerResolve::kFilter:
          case LayerResolve::kBox:
            standardLayerArgb(layers[li].description.content, acc.sums[rangeOf[li]], float(n), argb);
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
        storeResolvedPixel(argb, opaqueLayer(resolveRule[li], layers[li].description.content), &pixels[li][at]);
      }
      if (directComposite) {
        const float argb[4] = {1, shadeSum.x / float(n), shadeSum.y / float(n), shadeSum.z / float(n)};
        storeResolvedPixel(argb, true, &pixels[layerCount][at]);
      }
    }
  });
  if (Status e = finishTrace(scratch, recorded, stats, y0, y1); !e.isOk()) return e;
  for (const auto& w : touched)
    for (size_t li = 0; li < layerCount; ++li) anyWritten[li] |= w[li];
  }  // the per-pixel path
  stats.traceSeconds = secondsSince(t0);

  // 2. Resolve the stored layers (and the final colour when it is stored): the job's filter for
  // colour, the pixel's own sub-pixels for the other rules. Layers not stored as a, r, g, b
  // floats are converted first.
  t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<float>> converted(layerCount);
  std::vector<const float*> floats(layerCount, nullptr);
  std::vector<size_t> toConvert;
  for (size_t li = 0; li < layerCount; ++li) {
    if (!stored[li] || !written[li] || resolveRule[li] == LayerResolve::kMaskShare) continue;
    if (layers[li].description.dataType == LayerDataType::kArgbReal && !straightAlpha(layers[li]))
      floats[li] = reinterpret_cast<const float*>(storage.layerBytes(li).data());
    else
      toConvert.push_back(li);
  }
  parallelFor(toConvert.size(), threads, [&](size_t k, unsigned) {
    const size_t li = toConvert[k];
    const size_t count = size_t(subW) * rows;
    converted[li].resize(count * 4);
    const uint8_t* e = storage.layerBytes(li).data();
    const bool premultiply = straightAlpha(layers[li]);
    for (size_t i = 0; i < count; ++i) {
      float* argb = &converted[li][i * 4];
      elementToArgb(layers[li], e + i * layers[li].elementBytes, argb);
      if (premultiply)
        for (int c = 1; c < 4; ++c) argb[c] *= argb[0];
    }
  });
  for (const size_t li : toConvert) floats[li] = converted[li].data();
  std::vector<Status> errors(planes);
  std::vector<double> layerSeconds(planes * outRows, 0.0);
  parallelFor(planes * outRows, threads, [&](size_t item, unsigned) {
    const size_t li = item / outRows;
    const bool composite = li == layerCount;
    if (composite ? directComposite : !stored[li] || pixels[li].empty()) return;
    const uint32_t y = y0 + uint32_t(item % outRows);
    const auto ts = std::chrono::steady_clock::now();
    float* out = &pixels[li][size_t(y - y0) * W * 4];
    const bool opaque = composite || opaqueLayer(resolveRule[li], layers[li].description.content);
    if (!composite && !anyWritten[li]) {
      // Never written in this slab: every sub-pixel holds the default, so does every pixel.
      float def[4];
      std::memcpy(def, layers[li].description.defaultValue.data(), sizeof def);
      for (uint32_t x = 0; x < W; ++x) storeResolvedPixel(def, opaque, out + 4 * x);
    } else if (!composite && resolveRule[li] != LayerResolve::kFilter) {
      for (uint32_t x = 0; x < W; ++x) {
        float argb[4];
        resolveOwnSubpixels(resolveRule[li], floats[li], storage, li, S, x, y, argb);
        if (straightAlpha(layers[li])) unpremultiply(argb);
        storeResolvedPixel(argb, opaque, out + 4 * x);
      }
    } else {
      SubpixelSlab slab;
      slab.data = composite ? finalColour.data() : floats[li];
      slab.channels = 4;
      slab.firstRow = int(firstRow);
      slab.rows = int(rows);
      if (Status st = colourResolver.resolve(slab, int(y), int(y) + 1, out); !st.isOk()) {
        errors[li] = st;
        return;
      }
      const bool divide = !composite && straightAlpha(layers[li]);
      for (uint32_t x = 0; x < W; ++x) {
        float argb[4] = {out[4 * x], out[4 * x + 1], out[4 * x + 2], out[4 * x + 3]};
        if (divide) unpremultiply(argb);
        storeResolvedPixel(argb, opaque, out + 4 * x);
      }
    }
    layerSeconds[item] = secondsSince(ts);
  });
  for (const Status& e : errors)
    if (!e.isOk()) return e;
  for (size_t item = 0; item < planes * outRows; ++item)
    if (item / outRows < layerCount) stats.resolveSecondsPerLayer[item / outRows] += layerSeconds[item];
  stats.resolveSeconds = secondsSince(t0);

  // 3. Visible forms of data layers (8/16 bits) and PSD channel rows.
  t0 = std::chrono::steady_clock::now();
  result.layers.resize(layerCount);
  parallelFor(planes, threads, [&](size_t li, unsigned) {
    if (pixels[li].empty()) return;
    const bool composite = li == layerCount;
    const LayerContent content = composite ? LayerContent::kShadeColor : layers[li].description.content;
    float* px = pixels[li].data();
    if (rs.depth != 32 && isDataContent(content) && content != LayerContent::kPixelMask) {
      for (uint32_t y = 0; y < outRows; ++y)
        if (Status s = makeDataRowVisible(content, px + size_t(y) * W * 4, W); !s.isOk()) {
          errors[li] = s;
          return;
        }
    }
    LayerEncodeFormat format;
    format.depth = rs.depth;
    format.transfer = contentTransfer(content, rs.transfer);
    format.compression = compression;
    Result<EncodedLayerChannels> enc = encodeLayerRows(px, int(W), int(y0), int(y1), format);
    if (!enc.ok()) {
      errors[li] = enc.status();
      return;
    }
    if (composite) result.composite = std::move(enc).value();
    else result.layers[li] = std::move(enc).value();
    std::vector<float>().swap(pixels[li]);
  });
  for (const Status& e : errors)
    if (!e.isOk()) return e;
  stats.encodeSeconds = secondsSince(t0);
  return result;
}

Status FrameRenderer::Impl::finishTrace(const std::vector<TraceScratch>& scratch,
                                        std::vector<std::vector<RecordedRay>>& recorded, RenderStatistics& stats,
                                        uint32_t y0, uint32_t y1) {
  for (const TraceScratch& s : scratch)
    for (int k = 0; k < kRenderRayKinds; ++k) stats.rays[size_t(k)] += s.counters.count[size_t(k)];
  if (sink) {
    std::lock_guard<std::mutex> lock(sinkMutex);
    for (auto& r : recorded) sink->insert(sink->end(), r.begin(), r.end());
  }
  if (Status e = device->takeError("slab " + std::to_string(y0) + "-" + std::to_string(y1)); !e.isOk()) return e;
  return Status::ok();
}

Status FrameRenderer::Impl::callSlabShaders(uint32_t y0, uint32_t y1, int64_t firstRow, uint32_t rows,
                                            uint32_t pass, bool start, SlabLayerStorage& storage) {
  const RenderSettings& rs = settings;
  const int32_t S = rs.subpixels;
  const L_Rect slabRect{0, int32_t(firstRow), int32_t(rs.width) * S, int32_t(rows)};
  for (const std::unique_ptr<LayerShader>& shader : shaderSet->shaders()) {
    if (!shader->slabs()) continue;
    EIShaderSlabLayersRec rec;
    std::memset(&rec, 0, sizeof rec);
    rec.shadeRect = {0, 0, int32_t(rs.width) * S, int32_t(rs.height) * S};
    rec.shadeSlabRect = slabRect;
    rec.shadeImageRect = {0, 0, int32_t(rs.width), int32_t(rs.height)};
    rec.shadeSlabImageRect = {0, int32_t(y0), int32_t(rs.width), int32_t(y1 - y0)};
    rec.shadePixelWidth = rs.filter.width();
    rec.shadePixelScale = float(S);
    rec.shadePixelRatio = 1;  // square pixels
    rec.shadePerspectiveFlag = context.orthographic ? 0 : 1;
    rec.shaderPassStartFlag = start ? 1 : 0;
    rec.shaderPassNomer = pass;
    // The API's strings are not const (so the document's shaders compile); the copies keep the
    // host's own strings safe from a shader that writes anyway.
    std::string psd = psdPath, set = shader->name(), file = shader->fileName();
    rec.shaderFullPSDName = psd.data();
    rec.shaderSetName = set.data();
    rec.shaderFileName = file.data();
    rec.HostLayersReadProc = &hostLayersRead;
    rec.HostLayersWriteProc = &hostLayersWrite;
    SlabLayerAccess access(registry(), storage, slabRect, shader->label());
    Status st;
    {
      auto scope = access.bind();
      st = shader->slabLayers(rec);
    }
    if (!access.error().empty()) return Status::invalidArgument(access.error());
    if (!st.isOk()) return st;
  }
  return Status::ok();
}

Status FrameRenderer::Impl::traceWithShaders(uint32_t y0, uint32_t y1, uint32_t pyBegin, uint32_t pyEnd,
                                             int64_t firstRow, uint32_t rows, SlabLayerStorage& storage,
                                             std::vector<float>& finalColour, RenderStatistics& stats) {
  const RenderSettings& rs = settings;
  const uint32_t S = static_cast<uint32_t>(rs.subpixels);
  const uint32_t W = rs.width;
  const uint32_t subW = W * S;
  const uint32_t n = S * S;
  const unsigned threads = resolveThreadCount(rs.threads);
  // One run of pixels of a row: its sub-pixels' passes, kept for the whole slab because the
  // API fills pass by pass (every sub-pixel's pass 1, then pass 2, ...).
  struct TracedRun {
    std::vector<PassShade> passes;
    std::vector<uint32_t> start, count;  // by sub-pixel (pixel by pixel, row-major inside)
    std::vector<uint64_t> facetMask;
    uint32_t maxPasses = 0;
  };
  const uint32_t chunks = (W + kPixelsPerItem - 1) / kPixelsPerItem;
  const size_t items = size_t(pyEnd - pyBegin) * chunks;
  std::vector<TracedRun> runs(items);
  std::vector<TraceScratch> scratch(threads);
  std::vector<std::vector<RecordedRay>> recorded(sink ? threads : 0);
  for (unsigned t = 0; t < threads && sink; ++t) scratch[t].record = &recorded[t];
  const SubpixelTracer tracer(context);
  parallelFor(items, threads, [&](size_t item, unsigned worker) {
    TraceScratch& s = scratch[worker];
    TracedRun& run = runs[item];
    const uint32_t py = pyBegin + uint32_t(item / chunks);
    const uint32_t px0 = uint32_t(item % chunks) * kPixelsPerItem;
    const uint32_t px1 = std::min(W, px0 + kPixelsPerItem);
    for (uint32_t px = px0; px < px1; ++px) {
      tracer.tracePixel(px, py, s);
      for (uint32_t i = 0; i < n; ++i) {
        const PassShade* first = &s.passes[size_t(i) * s.stride];
        const uint64_t facet = s.passCount[i] > 0 && first->hit ? first->facet : 0;
        run.start.push_back(uint32_t(run.passes.size()));
        run.count.push_back(s.passCount[i]);
        run.facetMask.push_back(facetMaskOf(s, n, facet));
        run.passes.insert(run.passes.end(), first, first + s.passCount[i]);
        run.maxPasses = std::max(run.maxPasses, s.passCount[i]);
      }
    }
  });
  if (Status e = finishTrace(scratch, recorded, stats, y0, y1); !e.isOk()) return e;

  uint32_t lastPass = 1;
  for (const TracedRun& run : runs) lastPass = std::max(lastPass, run.maxPasses);
  std::vector<FillScratch> fillScratch(threads);
  std::vector<Status> errors(threads);
  std::atomic<bool> failed{false};
  for (uint32_t pass = 1; pass <= lastPass; ++pass) {
    if (Status st = callSlabShaders(y0, y1, firstRow, rows, pass, true, storage); !st.isOk()) return st;
    parallelFor(items, threads, [&](size_t item, unsigned worker) {
      if (failed.load(std::memory_order_relaxed)) return;
      TracedRun& run = runs[item];
      const uint32_t py = pyBegin + uint32_t(item / chunks);
      const uint32_t px0 = uint32_t(item % chunks) * kPixelsPerItem;
      for (size_t k = 0; k < run.count.size(); ++k) {
        if (run.count[k] < pass) continue;
        const uint32_t px = px0 + uint32_t(k / n), i = uint32_t(k % n);
        SubpixelPasses sub;
        sub.sx = px * S + i % S;
        sub.sy = int64_t(py) * S + i / S;
        sub.px = px;
        sub.py = py;
        sub.passes = std::span<PassShade>(run.passes.data() + run.start[k], run.count[k]);
        sub.facetMask = run.facetMask[k];
        if (Status st = fill->runPass(storage, sub, pass, fillScratch[worker]); !st.isOk()) {
          errors[worker] = st;
          failed = true;
          return;
        }
        // The composite takes the pass as the shaders left it (SET_PROPERTY of the shade colour).
        const PassShade& p = sub.passes[pass - 1];
        float* fc = &finalColour[(size_t(sub.sy - firstRow) * subW + sub.sx) * 4];
        if (pass == 1) fc[0] = 1;
        fc[1] += p.shade.x * p.weight;
        fc[2] += p.shade.y * p.weight;
        fc[3] += p.shade.z * p.weight;
      }
    });
    for (const Status& e : errors)
      if (!e.isOk()) return e;
    const uint32_t number = pass | (pass == lastPass ? EI_PASS_LAST : 0u);
    if (Status st = callSlabShaders(y0, y1, firstRow, rows, number, false, storage); !st.isOk()) return st;
  }
  return Status::ok();
}

FrameRenderer::FrameRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FrameRenderer::~FrameRenderer() = default;

Result<std::unique_ptr<FrameRenderer>> FrameRenderer::create(const Scene& scene, const RenderSettings& settings) {
  if (Status s = validateRenderSettings(settings); !s.isOk()) return s;
  auto impl = std::make_unique<Impl>();
  impl->scene = scene;
  impl->settings = settings;
  Scene& sc = impl->scene;
  addDefaultsWhereMissing(sc, float(settings.width) / float(settings.height));
  if (sc.meshes.empty()) return Status::invalidArgument("scene has no meshes: nothing to render");
  if (!settings.camera.empty()) {
    auto it = std::find_if(sc.cameras.begin(), sc.cameras.end(), [&](const Camera& c) { return c.name == settings.camera; });
    if (it == sc.cameras.end()) return Status::invalidArgument("camera '" + settings.camera + "': no camera of that name in the scene");
    impl->cameraIndex = uint32_t(it - sc.cameras.begin());
  }
  // The layers: the standard shader's (settings.layers), then the job's shaders' (InitLayers).
  Result<std::unique_ptr<ShaderSet>> shaderSet = ShaderSet::load(settings);
  if (!shaderSet.ok()) return shaderSet.status();
  impl->shaderSet = std::move(shaderSet).value();
  impl->registryPtr = &impl->shaderSet->registry();
  Impl& m = *impl;
  const auto& layers = m.registry().layers();
  std::vector<const LayerShader*> fillShaders;
  for (const auto& shader : m.shaderSet->shaders()) {
    m.shaderMode = m.shaderMode || shader->fills() || shader->slabs();
    if (shader->fills()) fillShaders.push_back(shader.get());
  }
  for (const RegisteredLayer& l : layers) {
    const LayerDescription& d = l.description;
    const bool process = (d.flags & kLayerFlagProcess) != 0;
    m.resolveRule.push_back(standardLayerResolve(d.content));
    m.written.push_back(slabCarriesLayer(l) ? 1 : 0);
    // The per-pixel path fills standard contents stored as floats only (and the pixel mask).
    if (l.elementBytes > 0 && !process &&
        (d.content == LayerContent::kCustom ||
         (d.dataType != LayerDataType::kArgbReal && d.content != LayerContent::kPixelMask)))
      m.shaderMode = true;
  }
  // A box filter of one pixel reads exactly the pixel's own sub-pixels: every layer is then
  // resolved while its pixel is traced, and no sub-pixel is stored (docs/rendering.md) — unless
  // shaders take part, which need every layer's sub-pixels (spec §3.3).
  const bool boxOfOnePixel = settings.filter.kind() == PixelFilterKind::kBox && settings.filter.width() == 1.0f;
  m.directComposite = boxOfOnePixel && !m.shaderMode;
  for (size_t li = 0; li < layers.size(); ++li) {
    const bool process = (layers[li].description.flags & kLayerFlagProcess) != 0;
    m.stored.push_back(m.shaderMode ? layers[li].elementBytes > 0 && !process
                                    : m.written[li] && m.resolveRule[li] == LayerResolve::kFilter && !boxOfOnePixel);
  }
  for (const RegisteredLayer& l : layers) {
    const std::pair<int32_t, int32_t> r{l.description.passFirst, l.description.passLast};
    auto it = std::find(m.ranges.begin(), m.ranges.end(), r);
    if (it == m.ranges.end()) it = m.ranges.insert(m.ranges.end(), r);
    m.rangeOf.push_back(uint32_t(it - m.ranges.begin()));
  }
  for (const auto& r : m.ranges) m.passOneIn.push_back(passInRange(r.first, r.second, 1) ? 1 : 0);
  if (m.shaderMode) m.fill = std::make_unique<LayerFill>(m.registry(), m.stored, fillShaders);
  EmbreeDeviceOptions dev;
  dev.threads = settings.threads;
  Result<std::shared_ptr<EmbreeDevice>> device = EmbreeDevice::process(dev);
  if (!device.ok()) return device.status();
  impl->device = device.value();
  Result<std::unique_ptr<TextureSampler>> tex = TextureSampler::create(sc);
  if (!tex.ok()) return tex.status();
  impl->textures = std::move(tex).value();
  impl->warnings = impl->textures->warnings();
  Result<SlabResolver> colour = SlabResolver::create(settings.filter, settings.subpixels, int(settings.width), int(settings.height));
  if (!colour.ok()) return colour.status();
  impl->colourResolver = colour.value();
  Result<bool> psb = psdUsesPsb(settings.width, settings.height, settings.format);
  if (!psb.ok()) return psb.status();
  impl->compression = psdChannelCompression(settings.width, settings.depth, psb.value(), PsdWriteOptions{});
  if (settings.slabRows > 0) {
    impl->slabRows = std::min(settings.slabRows, settings.height);
  } else {
    // Stored sub-pixels of a slab within the budget (so they stay in the CPU's last-level
    // cache), and at most kMaxAutoSlabRows rows so that progress moves.
    const size_t subW = size_t(settings.width) * uint32_t(settings.subpixels);
    size_t perSubpixelRow = impl->directComposite ? 0 : subW * 16;
    if (impl->shaderMode) perSubpixelRow += subW * 2 * sizeof(PassShade);  // the slab's passes
    for (size_t li = 0; li < impl->stored.size(); ++li)
      if (impl->stored[li]) perSubpixelRow += subW * impl->registry().layers()[li].elementBytes;
    const size_t perPixelRow = std::max<size_t>(perSubpixelRow * uint32_t(settings.subpixels), 1);
    impl->slabRows = uint32_t(std::clamp<size_t>(kSlabMemoryBudget / perPixelRow, 1,
                                                 std::min<size_t>(kMaxAutoSlabRows, settings.height)));
  }
  if (Status s = impl->setFrame(settings.frameFirst); !s.isOk()) return s;
  return std::unique_ptr<FrameRenderer>(new FrameRenderer(std::move(impl)));
}

Status FrameRenderer::setFrame(int32_t frame) { return impl_->setFrame(frame); }
int32_t FrameRenderer::frame() const { return impl_->frame; }
const RenderSettings& FrameRenderer::settings() const { return impl_->settings; }
const LayerRegistry& FrameRenderer::layers() const { return impl_->registry(); }
uint32_t FrameRenderer::slabRows() const { return impl_->slabRows; }
std::string FrameRenderer::isa() const { return impl_->device->isa(); }
bool FrameRenderer::perspective() const { return !impl_->context.orthographic; }
const std::vector<std::string>& FrameRenderer::warnings() const { return impl_->warnings; }
void FrameRenderer::recordRays(std::vector<RecordedRay>* sink) { impl_->sink = sink; }
Result<SlabResult> FrameRenderer::renderSlab(uint32_t y0, uint32_t y1) { return impl_->renderSlab(y0, y1); }

void FrameRenderer::setOutputPath(const std::string& psdPath) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(psdPath, ec);
  impl_->psdPath = ec ? psdPath : absolute.lexically_normal().string();
}

Result<std::vector<EncodedLayerChannels>> FrameRenderer::renderProcessedLayers(
    const std::function<bool()>& cancelled,
    const std::function<void(const std::string&, uint32_t, uint32_t)>& status) {
  ProcFrame frame;
  frame.psdPath = impl_->psdPath;
  frame.perspective = perspective();
  frame.cancelled = cancelled;
  frame.status = status;
  return impl_->shaderSet->processFrame(frame);
}

Status FrameRenderer::finishShaders() { return impl_->shaderSet->finish(); }

}  // namespace slabfarm
