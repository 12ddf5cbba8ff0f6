// JobLimits: the sizes a job may ask for, checked before anything is allocated for it — by the
// client before it reads or uploads the scene, by the master at submit (it trusts no client)
// and by `slabfarm render` before the scene is read (docs/limits.md). The settings table
// bounds each setting alone (a side <= 300000, subpixels <= 8); these bound their products,
// which is what memory and disk pay for, with defaults derived from the machine's memory.
// Plain values; the functions are pure (the default comes from a memory size passed in).
#pragma once

#include <cstdint>

#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm {

struct JobLimits {
  // A frame's layer data, uncompressed: width x height x (layers + composite) x 4 channels x
  // bytes per sample. What the in-process render and the Proc phase hold and the PSD holds.
  uint64_t maxFrameBytes = 0;
  // One pixel row of stored sub-pixels, the least a slab keeps on its worker: width x
  // subpixels^2 x (layers + composite) x 16 bytes (an RGBA float sample).
  uint64_t maxSubpixelRowBytes = 0;
  uint32_t maxFrames = 0;  // frames of one job (the master keeps a record per frame and slab)
};

// The defaults on a machine of `memoryBytes`: frames of half its memory, a sub-pixel row of a
// sixteenth, 100000 frames.
JobLimits defaultJobLimits(uint64_t memoryBytes);

// The layers a frame of these settings is sized with: the standard layers asked for plus the
// composite. Layer shaders' own layers are not known before they are loaded (the master counts
// them again then: docs/limits.md).
uint64_t frameLayerCount(const RenderSettings& settings);
// The sizes above for these settings, saturating at UINT64_MAX (never wrapping).
uint64_t frameBytes(const RenderSettings& settings);
uint64_t subpixelRowBytes(const RenderSettings& settings);

// OK, or the first limit the settings exceed, as one line naming the settings and the limit:
// "size 300000x300000, depth 8, 16 layers + composite: a frame of 6120000000000 bytes exceeds
// max-frame-bytes (12638089216 bytes, 11.8 GiB)".
Status checkJobLimits(const RenderSettings& settings, const JobLimits& limits);

}  // namespace slabfarm
