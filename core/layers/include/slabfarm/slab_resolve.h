// Slab resolve: anti-aliases the sub-pixels of a slab into its final pixels.
//
// A slab of pixel rows [y0, y1) renders the sub-pixel rows [y0·S − g, y1·S + g) of the frame
// (g = guardSubpixelRows, clipped at the frame edges) at full width W·S. The resolver filters
// them separably — rows first, then columns — with weight tables built once from the frame's
// geometry and normalised per pixel by the weight it receives (so frame borders, where taps
// are clipped, stay right). Each pixel is computed from the same sub-pixels, weights and
// summation order whatever slab it is in, so a slab's pixels are bit-identical to the same
// rows resolved from a whole-frame buffer (docs/anti-aliasing.md).
//
// Layout: sub-pixels row-major, each row W·S sub-pixels of C interleaved floats; pixels
// row-major, W pixels of C interleaved floats. The caller owns both buffers.
// A SlabResolver is immutable after create(): resolve() is const and safe to call from many
// threads at once (its scratch row is per call).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "slabfarm/pixel_filter.h"
#include "slabfarm/status.h"

namespace slabfarm {

// A half-open range of global sub-pixel rows.
struct SubpixelRowRange {
  int begin = 0;
  int end = 0;
  int count() const { return end - begin; }
};

// A view of a slab's sub-pixel data (not owned).
struct SubpixelSlab {
  const float* data = nullptr;  // rows × (W·S) × channels floats
  int channels = 0;             // C >= 1
  int firstRow = 0;             // the global sub-pixel row of data's first row
  int rows = 0;                 // sub-pixel rows in data
};

class SlabResolver {
 public:
  // Rejects subpixels outside 1..8 and a frame that is empty or wider/taller than 300000.
  static Result<SlabResolver> create(const PixelFilter& filter, int subpixels, int frameWidth,
                                     int frameHeight);

  const PixelFilter& filter() const { return filter_; }
  int subpixels() const { return s_; }
  int frameWidth() const { return width_; }
  int frameHeight() const { return height_; }
  int guardRows() const { return guard_; }

  // The sub-pixel rows a slab of pixel rows [y0, y1) renders: [y0·S − g, y1·S + g) clipped to
  // [0, H·S). REQUIRES: 0 <= y0 <= y1 <= frameHeight.
  SubpixelRowRange slabSubpixelRows(int y0, int y1) const;
  // The sub-pixel rows pixel rows [y0, y1) actually read (taps with zero weight trimmed): a
  // sub-range of slabSubpixelRows. REQUIRES as above, y0 < y1.
  SubpixelRowRange neededSubpixelRows(int y0, int y1) const;

  // Writes pixel rows [y0, y1) to pixels ((y1 − y0) × W × C floats). The slab may hold more
  // rows than needed (a whole frame is a slab too). Errors name what does not fit.
  Status resolve(const SubpixelSlab& slab, int y0, int y1, float* pixels) const;

 private:
  // The taps of every output pixel along one axis: pixel p reads sub-pixels
  // [first[p], first[p] + count[p]) with weights[offset[p] ...]; interior pixels share one
  // weight table, border pixels (clipped taps, renormalised) have their own.
  struct AxisTaps {
    std::vector<int32_t> first, count, offset;
    std::vector<float> weights;
  };
  static Result<AxisTaps> buildAxis(const PixelFilter& filter, int subpixels, int pixels,
                                    int guard);

  SlabResolver() = default;
  PixelFilter filter_;
  int s_ = 1, width_ = 0, height_ = 0, guard_ = 0;
  AxisTaps rows_, columns_;
};

}  // namespace slabfarm
