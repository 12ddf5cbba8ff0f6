// SlabPlan: a slab's rows, guard band and work items (see slab_plan.h).
#include "slab_plan.h"

#include <algorithm>
#include <string>

#include "slabfarm/thread_pool.h"

namespace slabfarm {

uint32_t SlabPlan::itemEndPixel(size_t item) const { return std::min(W, itemFirstPixel(item) + kPixelsPerItem); }

Result<SlabPlan> planSlab(const RenderSettings& rs, bool anyStored, const SlabResolver& colour, uint32_t y0,
                          uint32_t y1) {
  if (!(y0 < y1 && y1 <= rs.height))
    return Status::invalidArgument("slab rows [" + std::to_string(y0) + ", " + std::to_string(y1) +
                                   ") not inside the frame's " + std::to_string(rs.height) + " rows");
  SlabPlan p;
  p.y0 = y0;
  p.y1 = y1;
  p.S = static_cast<uint32_t>(rs.subpixels);
  p.W = rs.width;
  p.subW = p.W * p.S;
  p.n = p.S * p.S;
  p.threads = resolveThreadCount(rs.threads);
  p.anyStored = anyStored;
  // Layers resolved by the job's filter need their sub-pixels (and, for wide filters, a guard
  // band); the rest are resolved per pixel while tracing.
  const SubpixelRowRange need = anyStored ? colour.slabSubpixelRows(int(y0), int(y1))
                                          : SubpixelRowRange{int(y0 * p.S), int(y1 * p.S)};
  p.pyBegin = uint32_t(need.begin) / p.S;
  p.pyEnd = (uint32_t(need.end) + p.S - 1) / p.S;
  p.firstRow = int64_t(p.pyBegin) * p.S;
  p.rows = (p.pyEnd - p.pyBegin) * p.S;
  p.outRows = y1 - y0;
  return p;
}

}  // namespace slabfarm
