#include "worker_limits.h"

#include <algorithm>
#include <limits>
#include <string>

#include "slabfarm/job_limits.h"
#include "slabfarm/machine_memory.h"

namespace slabfarm::worker {

uint64_t slabBytes(const RenderSettings& settings, uint32_t rows) {
  RenderSettings slab = settings;
  slab.height = rows;
  const uint64_t stored = subpixelRowBytes(settings), result = frameBytes(slab);
  constexpr uint64_t kMax = std::numeric_limits<uint64_t>::max();
  if (rows != 0 && stored > kMax / rows) return kMax;
  const uint64_t storedAll = stored * rows;
  return storedAll > kMax - result ? kMax : storedAll + result;
}

Status checkSlabLimits(const RenderSettings& settings, uint32_t rows, uint64_t memoryBytes) {
  const uint64_t bytes = slabBytes(settings, rows), limit = memoryBytes / 2;
  if (bytes <= limit) return Status::ok();
  return Status::invalidArgument("a slab of " + std::to_string(rows) + " rows, size " + std::to_string(settings.width) +
                                 "x" + std::to_string(settings.height) + ", subpixels " +
                                 std::to_string(settings.subpixels) + ": " + std::to_string(bytes) +
                                 " bytes, over half of this worker's memory (" + byteCountText(limit) + ")");
}

BundleLimits fetchLimits(uint64_t memoryBytes) {
  BundleLimits l;
  l.maxBytes = std::min(l.maxBytes, memoryBytes / 4);
  return l;
}

}  // namespace slabfarm::worker
