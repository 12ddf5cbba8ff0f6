// The worker's own bounds on what a master's messages make it allocate (docs/limits.md):
//  - one slab: its stored sub-pixels (rows x a row of sub-pixels, job_limits.h) and its
//    result's raw rows, together at most half of this machine's memory. Checked by
//    SlabRunner::run before the job's renderer is made, so a master with larger limits than
//    this worker's memory fails the slab here (it goes elsewhere) instead of the worker
//    running out of memory;
//  - one fetched scene file (a blob is held whole while it arrives): at most a quarter of the
//    memory, and never more than the bundle format's 4 GiB (scene_fetch.cpp).
// Pure functions; thread-safe.
#pragma once

#include <cstdint>

#include "slabfarm/render_settings.h"
#include "slabfarm/scene_bundle.h"
#include "slabfarm/status.h"

namespace slabfarm::worker {

// Stored sub-pixels plus raw result rows of a slab of `rows` rows, saturating.
uint64_t slabBytes(const RenderSettings& settings, uint32_t rows);

// OK, or "a slab of 64 rows, size 300000x300000, subpixels 8: 7400000000000 bytes, over half of
// this worker's memory (12 GiB)".
Status checkSlabLimits(const RenderSettings& settings, uint32_t rows, uint64_t memoryBytes);

// The bounds a scene file fetched from the master is held to on a machine of `memoryBytes`.
BundleLimits fetchLimits(uint64_t memoryBytes);

}  // namespace slabfarm::worker
