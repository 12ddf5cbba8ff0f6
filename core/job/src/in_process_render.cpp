// The in-process render loop over frames (slabfarm/in_process_render.h).
#include "slabfarm/in_process_render.h"

#include <algorithm>
#include <memory>

#include "slabfarm/frame_renderer.h"
#include "slabfarm/frame_writer.h"

namespace slabfarm {
namespace {

// One frame: its slabs in row order, its Proc phase after the whole frame, then its PSD (one
// write, whole).
Result<RenderedFrame> renderFrame(FrameRenderer& renderer, const RenderSettings& settings, int32_t f,
                                  std::string path, const RenderProgress& progress, const RenderLog& log,
                                  const std::function<bool()>& cancelled) {
  if (f != renderer.frame())
    if (Status s = renderer.setFrame(f); !s.isOk()) return s.withContext("frame " + std::to_string(f));
  const uint32_t rows = renderer.slabRows();
  const uint32_t total = (settings.height + rows - 1) / rows;
  std::vector<SlabResult> slabs;
  RenderedFrame out;
  out.frame = f;
  out.path = std::move(path);
  renderer.setOutputPath(out.path);
  for (uint32_t k = 0; k < total; ++k) {
    if (cancelled && cancelled())
      return Status::cancelled("frame " + std::to_string(f) + ": cancelled before slab " + std::to_string(k + 1) +
                               " of " + std::to_string(total) + "; " + out.path + " not written");
    const uint32_t y0 = k * rows, y1 = std::min(settings.height, y0 + rows);
    Result<SlabResult> r = renderer.renderSlab(y0, y1);
    if (!r.ok()) return r.status().withContext("frame " + std::to_string(f));
    out.statistics += r.value().statistics;
    slabs.push_back(std::move(r).value());
    if (progress) progress(f, k + 1, total);
  }
  Result<std::vector<EncodedLayerChannels>> processed =
      renderer.renderProcessedLayers(cancelled, procStatusLines(f, log));
  if (!processed.ok()) return processed.status().withContext("frame " + std::to_string(f));
  if (Status s = writeFrame(renderer.layers(), settings, f, std::move(slabs), std::move(processed).value(), out.path);
      !s.isOk())
    return s;
  return out;
}

}  // namespace

Result<std::vector<RenderedFrame>> renderFramesInProcess(const Scene& scene, const RenderSettings& settings,
                                                         const std::string& outputPattern,
                                                         const RenderProgress& progress,
                                                         const RenderLog& log,
                                                         const std::function<bool()>& cancelled) {
  Result<std::unique_ptr<FrameRenderer>> created = FrameRenderer::create(scene, settings);
  if (!created.ok()) return created.status();
  FrameRenderer& renderer = *created.value();
  if (log) {
    for (const std::string& w : renderer.warnings()) log("warning: " + w);
    // The kernels decide the exact rays: recorded so that a render can be reproduced.
    log("embree isa " + renderer.isa() + ", " + std::to_string(renderer.slabRows()) + " rows per slab");
  }
  const bool several = settings.frameLast > settings.frameFirst;
  std::vector<RenderedFrame> done;
  for (int32_t f = settings.frameFirst; f <= settings.frameLast; ++f) {
    Result<RenderedFrame> frame =
        renderFrame(renderer, settings, f, frameOutputPath(outputPattern, f, several), progress, log, cancelled);
    if (!frame.ok()) return frame.status();
    done.push_back(std::move(frame).value());
  }
  if (Status st = renderer.finishShaders(); !st.isOk()) return st;
  return done;
}

}  // namespace slabfarm
