// The in-process render loop over frames (slabfarm/in_process_render.h).
#include "slabfarm/in_process_render.h"

#include <algorithm>
#include <memory>

#include "slabfarm/frame_assembly.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/psd_writer.h"

namespace slabfarm {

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
    if (f != renderer.frame())
      if (Status s = renderer.setFrame(f); !s.isOk()) return s.withContext("frame " + std::to_string(f));
    const uint32_t rows = renderer.slabRows();
    const uint32_t total = (settings.height + rows - 1) / rows;
    std::vector<SlabResult> slabs;
    RenderedFrame out;
    out.frame = f;
    out.path = frameOutputPath(outputPattern, f, several);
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
    // The Proc phase: after the whole frame, before its PSD is written (one write, whole).
    std::string lastStatus;
    Result<std::vector<EncodedLayerChannels>> processed = renderer.renderProcessedLayers(
        cancelled, [&](const std::string& status, uint32_t, uint32_t) {
          if (log && !status.empty() && status != lastStatus) log("frame " + std::to_string(f) + ": " + status);
          lastStatus = status;
        });
    if (!processed.ok()) return processed.status().withContext("frame " + std::to_string(f));
    Result<PsdDocument> doc = assembleFrame(renderer.layers(), settings, std::move(slabs), std::move(processed).value());
    if (!doc.ok()) return doc.status();
    PsdWriteOptions options;
    options.format = settings.format;
    options.threads = settings.threads;
    if (Status s = writePsd(doc.value(), out.path, options); !s.isOk()) return s;
    done.push_back(std::move(out));
  }
  if (Status st = renderer.finishShaders(); !st.isOk()) return st;
  return done;
}

}  // namespace slabfarm
