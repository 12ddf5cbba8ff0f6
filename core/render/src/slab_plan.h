// SlabPlan: the geometry of one slab — its own pixel rows, the pixel rows it traces (the
// filter's guard band included when any layer is stored), the sub-pixel rows it stores, and
// the trace's work items (runs of kPixelsPerItem pixels of one traced row).
// Ownership: plain values. Thread contract: immutable once made; read by every worker.
#pragma once

#include <cstddef>
#include <cstdint>

#include "slabfarm/render_settings.h"
#include "slabfarm/slab_resolve.h"
#include "slabfarm/status.h"

namespace slabfarm {

struct SlabPlan {
  static constexpr uint32_t kPixelsPerItem = 32;  // trace work item: a run of pixels

  uint32_t y0 = 0, y1 = 0;           // the slab's own pixel rows [y0, y1)
  uint32_t S = 1;                    // sub-pixels per pixel side
  uint32_t W = 0;                    // frame width in pixels
  uint32_t subW = 0;                 // W * S
  uint32_t n = 1;                    // S * S sub-pixels per pixel
  uint32_t pyBegin = 0, pyEnd = 0;   // pixel rows traced
  int64_t firstRow = 0;              // the first stored sub-pixel row (pyBegin * S)
  uint32_t rows = 0;                 // sub-pixel rows traced (and stored, when any layer is)
  uint32_t outRows = 0;              // y1 - y0
  bool anyStored = false;            // whether any sub-pixel is kept (see LayerPlan)
  unsigned threads = 1;              // settings.threads resolved: worker indices 0..threads-1

  uint32_t chunks() const { return (W + kPixelsPerItem - 1) / kPixelsPerItem; }
  size_t traceItems() const { return size_t(pyEnd - pyBegin) * chunks(); }
  // Work item `item`: pixel row py, pixels [px0, px1).
  uint32_t itemRow(size_t item) const { return pyBegin + uint32_t(item / chunks()); }
  uint32_t itemFirstPixel(size_t item) const { return uint32_t(item % chunks()) * kPixelsPerItem; }
  uint32_t itemEndPixel(size_t item) const;
  // Whether pixel row py is one of the slab's own (guard-band rows only feed stored layers).
  bool ownRow(uint32_t py) const { return py >= y0 && py < y1; }
};

// The plan of slab [y0, y1). `anyStored` from LayerPlan::anyStored(); `colour` is the job's
// filter, which says how far the guard band reaches. Errors: the rows are not inside the frame.
Result<SlabPlan> planSlab(const RenderSettings& settings, bool anyStored, const SlabResolver& colour,
                          uint32_t y0, uint32_t y1);

}  // namespace slabfarm
