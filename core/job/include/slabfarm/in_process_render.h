// renderFramesInProcess: the in-process path of `slabfarm render` (`--workers 0`, the reference
// every farm render must equal byte for byte): a FrameRenderer renders each frame slab by slab,
// the Proc phase runs, the frame is assembled and written.
// Thread contract: one call renders one job; the renderer uses settings.threads inside.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "slabfarm/render_settings.h"
#include "slabfarm/scene.h"
#include "slabfarm/slab_result.h"
#include "slabfarm/status.h"

namespace slabfarm {

// Progress of an in-process render: slabs done of the frame's total, after each slab, on the
// calling thread.
using RenderProgress = std::function<void(int32_t frame, uint32_t slabsDone, uint32_t slabsTotal)>;

struct RenderedFrame {
  int32_t frame = 0;
  std::string path;
  RenderStatistics statistics;
};

// Lines for the render log ("warning: ..." for problems, never errors; plain facts otherwise).
using RenderLog = std::function<void(const std::string& line)>;

// The in-process path (`--workers 0`): every frame of settings, slab by slab, then its Proc
// phase, each written to frameOutputPath(outputPattern, frame, ...) through writeFrame (temporary
// name + rename: a failed or cancelled frame leaves no PSD). `log` gets the renderer's warnings
// and its Embree ISA before the first frame, and the Proc phase's status lines. `cancelled` is
// polled between slabs and by the Proc phase; when it says so the render stops with a
// kCancelled status.
Result<std::vector<RenderedFrame>> renderFramesInProcess(const Scene& scene,
                                                         const RenderSettings& settings,
                                                         const std::string& outputPattern,
                                                         const RenderProgress& progress = {},
                                                         const RenderLog& log = {},
                                                         const std::function<bool()>& cancelled = {});

}  // namespace slabfarm
