// FrameRenderer: per-frame state, the slab loop (trace -> layer storage -> resolve -> encode).
#include "slabfarm/frame_renderer.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>

#include "camera_rays.h"
#include "embree_device.h"
#include "parallel_for.h"
#include "ray_scene.h"
#include "slabfarm/slab_layer_storage.h"
#include "slabfarm/slab_resolve.h"
#include "standard_layers.h"
#include "subpixel_tracer.h"
#include "texture_sampler.h"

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

const char* renderRayKindName(int kind) {
  static const char* const kNames[kRenderRayKinds] = {"primary", "shadow", "reflection", "refraction"};
  return kind >= 0 && kind < kRenderRayKinds ? kNames[kind] : "unknown";
}

RenderStatistics& RenderStatistics::operator+=(const RenderStatistics& o) {
  for (int k = 0; k < kRenderRayKinds; ++k) rays[size_t(k)] += o.rays[size_t(k)];
  traceSeconds += o.traceSeconds;
  resolveSeconds += o.resolveSeconds;
  encodeSeconds += o.encodeSeconds;
  if (resolveSecondsPerLayer.size() < o.resolveSecondsPerLayer.size())
    resolveSecondsPerLayer.resize(o.resolveSecondsPerLayer.size(), 0.0);
  for (size_t i = 0; i < o.resolveSecondsPerLayer.size(); ++i) resolveSecondsPerLayer[i] += o.resolveSecondsPerLayer[i];
  return *this;
}

struct FrameRenderer::Impl {
  Scene scene;
  RenderSettings settings;
  uint32_t cameraIndex = 0;
  std::shared_ptr<EmbreeDevice> device;
  std::unique_ptr<RayScene> rays;
  std::unique_ptr<TextureSampler> textures;
  LayerRegistry registry;
  std::vector<LayerResolve> resolveRule;  // by registry index
  std::vector<char> stored;               // by registry index: sub-pixels kept for the filter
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

static bool opaqueLayer(LayerResolve rule, LayerContent content) {
  return rule == LayerResolve::kFilter || rule == LayerResolve::kMaskShare ||
         content == LayerContent::kCoverage || content == LayerContent::kMotionBlur;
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
  const auto& layers = registry.layers();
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
  SlabLayerStorage storage(registry, subW, firstRow, anyStored ? rows : 0, stored);
  const size_t planes = layerCount + 1;  // the last is the composite
  std::vector<std::vector<float>> pixels(planes);
  for (size_t li = 0; li < planes; ++li)
    if (li == layerCount || layers[li].elementBytes > 0) pixels[li].assign(size_t(outRows) * W * 4, 0.0f);
  std::vector<float> finalColour(directComposite ? 0 : size_t(subW) * rows * 4, 0.0f);  // a, r, g, b
  std::vector<TraceScratch> scratch(threads);
  std::vector<PixelAccumulator> accumulators(threads);
  std::vector<std::vector<RecordedRay>> recorded(sink ? threads : 0);
  for (unsigned t = 0; t < threads && sink; ++t) scratch[t].record = &recorded[t];
  std::vector<std::vector<char>> touched(threads, std::vector<char>(layerCount, 0));
  // The layers each sub-pixel feeds, by how (so the per-sub-pixel loop does no dispatch).
  std::vector<size_t> storedLayers, majorityLayers, maskShareLayers;
  for (size_t li = 0; li < layerCount; ++li) {
    if (layers[li].elementBytes == 0) continue;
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
          facetMask = 0;
          if (facet != 0)
            for (uint32_t j = 0; j < n; ++j)
              if (s.passCount[j] > 0 && s.passes[size_t(j) * s.stride].facet == facet) facetMask |= uint64_t(1) << j;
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
        if (stored[li] || layers[li].elementBytes == 0) continue;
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
  for (const TraceScratch& s : scratch)
    for (int k = 0; k < kRenderRayKinds; ++k) stats.rays[size_t(k)] += s.counters.count[size_t(k)];
  if (sink) {
    std::lock_guard<std::mutex> lock(sinkMutex);
    for (auto& r : recorded) sink->insert(sink->end(), r.begin(), r.end());
  }
  if (Status e = device->takeError("slab " + std::to_string(y0) + "-" + std::to_string(y1)); !e.isOk()) return e;
  stats.traceSeconds = secondsSince(t0);

  // 2. Resolve the stored layers (and the final colour when it is stored) with the filter.
  t0 = std::chrono::steady_clock::now();
  std::vector<char> anyWritten(layerCount, 0);
  for (const auto& w : touched)
    for (size_t li = 0; li < layerCount; ++li) anyWritten[li] |= w[li];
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
    } else {
      SubpixelSlab slab;
      slab.data = composite ? finalColour.data() : reinterpret_cast<const float*>(storage.layerBytes(li).data());
      slab.channels = 4;
      slab.firstRow = int(firstRow);
      slab.rows = int(rows);
      if (Status st = colourResolver.resolve(slab, int(y), int(y) + 1, out); !st.isOk()) {
        errors[li] = st;
        return;
      }
      for (uint32_t x = 0; x < W; ++x) {
        const float argb[4] = {out[4 * x], out[4 * x + 1], out[4 * x + 2], out[4 * x + 3]};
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
  // Standard layers in spec order; with groups by kind, each kind under its group layer (a layer
  // without pixel data that the others name as parent: a PSD group).
  uint32_t groupId = 0;
  bool inDataGroup = false;
  for (LayerContent c : settings.layers) {
    if (settings.groups == LayerGrouping::kByKind && (groupId == 0 || (isDataContent(c) && !inDataGroup))) {
      inDataGroup = isDataContent(c);
      Result<uint32_t> g = impl->registry.create(standardGroupDescription(inDataGroup ? "Data" : "Shading"));
      if (!g.ok()) return g.status();
      groupId = g.value();
      impl->resolveRule.push_back(LayerResolve::kFilter);
    }
    LayerDescription d = standardLayerDescription(c);
    d.parentId = groupId;
    Result<uint32_t> id = impl->registry.create(d);
    if (!id.ok()) return id.status();
    impl->resolveRule.push_back(standardLayerResolve(c));
  }
  // A box filter of one pixel reads exactly the pixel's own sub-pixels: every layer is then
  // resolved while its pixel is traced, and no sub-pixel is stored (docs/rendering.md).
  const bool boxOfOnePixel = settings.filter.kind() == PixelFilterKind::kBox && settings.filter.width() == 1.0f;
  impl->directComposite = boxOfOnePixel;
  for (size_t li = 0; li < impl->resolveRule.size(); ++li)
    impl->stored.push_back(impl->resolveRule[li] == LayerResolve::kFilter && !boxOfOnePixel);
  for (const RegisteredLayer& l : impl->registry.layers()) {
    const std::pair<int32_t, int32_t> r{l.description.passFirst, l.description.passLast};
    auto it = std::find(impl->ranges.begin(), impl->ranges.end(), r);
    if (it == impl->ranges.end()) it = impl->ranges.insert(impl->ranges.end(), r);
    impl->rangeOf.push_back(uint32_t(it - impl->ranges.begin()));
  }
  for (const auto& r : impl->ranges) impl->passOneIn.push_back(passInRange(r.first, r.second, 1) ? 1 : 0);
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
    for (size_t li = 0; li < impl->stored.size(); ++li)
      if (impl->stored[li]) perSubpixelRow += subW * impl->registry.layers()[li].elementBytes;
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
const LayerRegistry& FrameRenderer::layers() const { return impl_->registry; }
uint32_t FrameRenderer::slabRows() const { return impl_->slabRows; }
std::string FrameRenderer::isa() const { return impl_->device->isa(); }
const std::vector<std::string>& FrameRenderer::warnings() const { return impl_->warnings; }
void FrameRenderer::recordRays(std::vector<RecordedRay>* sink) { impl_->sink = sink; }
Result<SlabResult> FrameRenderer::renderSlab(uint32_t y0, uint32_t y1) { return impl_->renderSlab(y0, y1); }

}  // namespace slabfarm
