// probeRowCosts: what each pixel row of a job's frame costs to render, measured by a cheap
// low-resolution pre-pass — the job's own settings (layers, shaders, sub-pixels, filter) at
// 1/scale of the width and of the height, one thread, one low-resolution row per slab, each
// timed in thread CPU time (so other processes on the machine do not inflate it). The farm's
// master cuts slabs of equal cost from it (docs/slab-planning.md); it never changes a byte of
// the output, only where slabs start.
//
// Ownership: the probe's renderer and scene live for the call; the files the job's shaders
// write while probing go below options.scratch, which the call removes.
// Thread contract: one call at a time per scratch folder; runs on the calling thread only
// (threads = 1), so it can run as a task of the process's pool beside other work.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm {

struct RowCostProbeOptions {
  uint32_t scale = 8;                // the probe renders about 1/scale² of the frame's pixels
  std::filesystem::path scratch;     // a folder of its own for the shaders' files (removed)
  double maxSeconds = 0;             // wall time allowed, set-up included (0: no limit)
};

struct RowCosts {
  std::vector<double> perRow;        // one per full-resolution row: estimated thread-seconds
  uint64_t storedBytesPerRow = 0;    // what a full-resolution slab holds per row (FrameRenderer)
  // A full-resolution row's encoded result at most (raw samples: width x 4 channels x depth/8
  // for every layer a slab carries and the composite): what the master receives per row.
  uint64_t resultBytesPerRow = 0;
  double seconds = 0;                // the probe's own wall time, set-up included
};

// Probes frame settings.frameFirst of the scene file. Errors: the scene's load error, the
// renderer's (settings, shaders), an unusable scratch folder, scale 0, the time allowed spent
// ("row cost probe: over its 5 s after 40 of 135 rows").
Result<RowCosts> probeRowCosts(const std::filesystem::path& sceneFile, const RenderSettings& settings,
                               const RowCostProbeOptions& options);

}  // namespace slabfarm
