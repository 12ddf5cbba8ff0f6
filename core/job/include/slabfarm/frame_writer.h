// writeFrame: how every frame ends, in this process (renderFramesInProcess) and on the farm's
// master (JobAssembler) alike — its slab results and Proc layers assembled into the frame's
// document (assembleFrame) and written through writePsd, or writeExr for `format = exr`
// (both: temporary name + rename, so a failed write leaves no file). procStatusLines: the Proc phase's status strings as the log lines both
// paths print.
// Thread contract: pure functions of their arguments (writeFrame writes the one file it names;
// the writer encodes with settings.threads).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "slabfarm/layer_encoding.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/output_folder.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/slab_result.h"
#include "slabfarm/status.h"

namespace slabfarm {

// Frame `frame` from its slab results (any order; they must tile [0, height)) and its Proc
// layers (by registry index; empty when there are none), written to `path` in the settings'
// format. The rows are moved out. Errors: assembly's with "frame N: " before them; the
// writer's as it gives them (they name the path).
// With `thumbnail` set, a written frame also gets its composite's thumbnail (frame_thumbnail.h)
// at thumbnail->png; how that went is thumbnail->written: a thumbnail that fails does not fail
// the frame (the master's monitor, docs/monitor.md).
struct FrameThumbnailRequest {
  std::filesystem::path png;
  Status written = Status::cancelled("not written: the frame was not");
};
Status writeFrame(const LayerRegistry& layers, const RenderSettings& settings, int32_t frame,
                  std::vector<SlabResult> slabs, std::vector<EncodedLayerChannels> processed,
                  const OutputTarget& target, FrameThumbnailRequest* thumbnail = nullptr);

// The Proc phase's status callback (status, lines written, total), as ShaderSet::processFrame
// and FrameRenderer::renderProcessedLayers take it.
using ProcStatus = std::function<void(const std::string& status, uint32_t lines, uint32_t total)>;

// A ProcStatus that logs "frame N: <status>" each time a shader's status string changes (empty
// ones are skipped): what the shader shows, not every line it writes. Null when `log` is.
ProcStatus procStatusLines(int32_t frame, std::function<void(const std::string& line)> log);

}  // namespace slabfarm
