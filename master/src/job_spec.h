// JobSpec: what the scheduler needs to know about a submitted job — its priority, its frames and
// their slabs (rows and cost estimate, cut by the caller) and the shaders a worker must hold to
// render it. The scene bundle, the settings and the output pattern stay with the caller (the
// socket loop), keyed by the job id the scheduler assigns.
//
// Errors: validateJobSpec returns one line naming the part that is wrong
// ("job: frame 3 slab 2: rows [64, 32): empty").
// Thread contract: plain values; validateJobSpec is a pure function.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "slabfarm/shader_identity.h"
#include "slabfarm/status.h"

namespace slabfarm::master {

struct SlabSpec {
  uint32_t y0 = 0, y1 = 0;  // pixel rows [y0, y1)
  double cost = 0;          // estimate, any unit; only the order matters (costliest first)
};

struct FrameSpec {
  int32_t frame = 0;
  std::vector<SlabSpec> slabs;  // top to bottom, contiguous from row 0
};

struct JobSpec {
  int32_t priority = 0;               // higher first; equal priorities first come, first served
  std::vector<FrameSpec> frames;      // dispatched in this order
  std::vector<ShaderIdentity> shaders;  // a worker lacking any of them never gets the job
};

// Checks: at least one frame, no frame number twice, every frame with at least one slab, slabs
// non-empty, contiguous and starting at row 0 (so stitching is concatenation in slab order),
// costs finite and >= 0, shader names non-empty and not listed twice.
Status validateJobSpec(const JobSpec& spec);

}  // namespace slabfarm::master
