// FrameRenderer: per-job setup, per-frame state, and the slab as named steps — plan the slab,
// trace it (per pixel, or in shader mode pass by pass around the shaders), resolve the stored
// layers, encode every plane (docs/rendering.md, "One slab").
#include "slabfarm/frame_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>

#include "camera_rays.h"
#include "embree_device.h"
#include "layer_fill.h"
#include "layer_plan.h"
#include "ray_scene.h"
#include "shader_slab.h"
#include "slab_encode.h"
#include "slab_layer_resolve.h"
#include "slab_plan.h"
#include "slab_state.h"
#include "slab_trace.h"
#include "slabfarm/shader_set.h"
#include "slabfarm/slab_resolve.h"
#include "slabfarm/texture_sampler.h"
#include "subpixel_tracer.h"
#include "trace_workers.h"

namespace slabfarm {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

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
  const LayerRegistry& registry() const { return shaderSet->registry(); }
  LayerPlan plan;                         // how each layer is rendered
  std::unique_ptr<LayerFill> fill;        // shader mode only
  std::string psdPath;                    // shaderFullPSDName
  SlabResolver colourResolver = SlabResolver::create(PixelFilter(), 1, 1, 1).value();
  PsdCompression compression = PsdCompression::kRle;
  uint32_t slabRows = 1;
  int32_t frame = 0;
  FrameContext context;
  std::vector<RecordedRay>* sink = nullptr;
  std::mutex sinkMutex;
  std::vector<std::string> warnings;

  Status setFrame(int32_t f);
  // The steps of a slab: plan, trace, resolve, encode.
  Result<SlabResult> renderSlab(uint32_t y0, uint32_t y1);
  SlabContext slabContext() const {
    return SlabContext{settings, registry(), plan, context, colourResolver, compression};
  }
  // Fills the buffers' storage, final colour and per-pixel layers; ray counts into stats.
  Status traceSlab(const SlabContext& c, const SlabPlan& slab, SlabBuffers& buffers, RenderStatistics& stats);
  // After a trace: the workers' ray counts and recorded rays, and any error Embree reported.
  Status finishTrace(TraceWorkers& workers, const SlabPlan& slab, RenderStatistics& stats);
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
  c.shadeRecords = plan.shaderMode;
  c.meshOpaque.clear();
  for (const Mesh& m : scene.meshes) c.meshOpaque.push_back(scene.materials[m.material].alphaMode == AlphaMode::kOpaque);
  c.pixelFootprint = c.orthographic ? 2 * cam.ymag / float(rs.height)
                                    : 2 * std::tan(cam.verticalFov(aspect) / 2) / float(rs.height);
  return Status::ok();
}

Result<SlabResult> FrameRenderer::Impl::renderSlab(uint32_t y0, uint32_t y1) {
  // Embree's flush-to-zero for the whole slab on this thread too: the shaders' SlabLayers calls
  // run here, between the parallel steps (whose items set it for themselves).
  const FlushDenormalsToZeroScope denormals;
  Result<SlabPlan> planned = planSlab(settings, plan.anyStored(), colourResolver, y0, y1);
  if (!planned.ok()) return planned.status();
  const SlabPlan& slab = planned.value();
  const SlabContext c = slabContext();
  SlabResult result;
  result.frame = frame;
  result.y0 = y0;
  result.y1 = y1;
  RenderStatistics& stats = result.statistics;
  stats.resolveSecondsPerLayer.assign(registry().layers().size(), 0.0);

  auto t0 = std::chrono::steady_clock::now();
  SlabBuffers buffers(registry(), plan, slab);
  if (Status st = traceSlab(c, slab, buffers, stats); !st.isOk()) return st;
  stats.traceSeconds = secondsSince(t0);

  t0 = std::chrono::steady_clock::now();
  if (Status st = resolveStoredLayers(c, slab, buffers, stats.resolveSecondsPerLayer); !st.isOk()) return st;
  stats.resolveSeconds = secondsSince(t0);

  t0 = std::chrono::steady_clock::now();
  if (Status st = encodeSlabLayers(c, slab, buffers, result); !st.isOk()) return st;
  stats.encodeSeconds = secondsSince(t0);
  return result;
}

Status FrameRenderer::Impl::traceSlab(const SlabContext& c, const SlabPlan& slab, SlabBuffers& buffers,
                                      RenderStatistics& stats) {
  TraceWorkers workers(slab.threads, sink != nullptr);
  if (!plan.shaderMode) {
    traceSlabPerPixel(c, slab, buffers, workers);
    return finishTrace(workers, slab, stats);
  }
  ShaderSlab shaderSlab(c, slab, *shaderSet, *fill, psdPath);
  shaderSlab.trace(workers);
  if (Status st = finishTrace(workers, slab, stats); !st.isOk()) return st;
  if (Status st = shaderSlab.runPasses(buffers); !st.isOk()) return st;
  buffers.anyWritten.assign(buffers.anyWritten.size(), 1);
  return Status::ok();
}

Status FrameRenderer::Impl::finishTrace(TraceWorkers& workers, const SlabPlan& slab, RenderStatistics& stats) {
  workers.gather(stats, sink, sinkMutex);
  return device->takeError("slab " + std::to_string(slab.y0) + "-" + std::to_string(slab.y1));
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
  impl->plan = planLayers(impl->registry(), impl->shaderSet->shaders(), settings.filter);
  if (impl->plan.shaderMode) impl->fill = std::make_unique<LayerFill>(impl->registry(), impl->plan.stored, impl->plan.fillShaders);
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
  Result<bool> psb = psdUsesPsb(settings.width, settings.height, psdFormatOf(settings.format));
  if (!psb.ok()) return psb.status();
  impl->compression = psdChannelCompression(settings.width, settings.depth, psb.value(), PsdWriteOptions{});
  impl->slabRows = chooseSlabRows(settings, impl->plan, impl->registry());
  if (Status s = impl->setFrame(settings.frameFirst); !s.isOk()) return s;
  return std::unique_ptr<FrameRenderer>(new FrameRenderer(std::move(impl)));
}

Status FrameRenderer::setFrame(int32_t frame) { return impl_->setFrame(frame); }
int32_t FrameRenderer::frame() const { return impl_->frame; }
const RenderSettings& FrameRenderer::settings() const { return impl_->settings; }
const LayerRegistry& FrameRenderer::layers() const { return impl_->registry(); }
uint32_t FrameRenderer::slabRows() const { return impl_->slabRows; }
uint64_t FrameRenderer::storedBytesPerRow() const {
  return storedBytesPerPixelRow(impl_->settings, impl_->plan, impl_->registry());
}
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
