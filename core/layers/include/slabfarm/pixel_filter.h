// Pixel filter: the separable reconstruction filter that anti-aliases sub-pixels into pixels.
//
// f(x, y) = g(x)·g(y), x and y in output pixels from the pixel centre, zero beyond the radius
// r = width / 2. The formulas and default widths follow OpenImageIO 2.4's Filter2D (the unit
// test compares against it): box 1, triangle 2, gaussian 3, mitchell 4, blackman-harris 3.
// Weights are not normalised here; SlabResolver divides by the weight each pixel receives.
// Negative lobes (mitchell) are kept; see docs/anti-aliasing.md for the per-layer rules.
//
// A PixelFilter is a small value; every function is pure and thread-safe.
#pragma once

#include <string>
#include <string_view>

#include "slabfarm/status.h"

namespace slabfarm {

enum class PixelFilterKind { kBox, kTriangle, kGaussian, kMitchell, kBlackmanHarris };

// Accepted widths, in pixels. Below 1 a sub-pixel grid could leave a pixel with no weight.
inline constexpr float kMinPixelFilterWidth = 1.0f;
inline constexpr float kMaxPixelFilterWidth = 16.0f;

const char* pixelFilterKindName(PixelFilterKind kind);  // "box", ..., "blackman-harris"
float defaultPixelFilterWidth(PixelFilterKind kind);    // full width in pixels

class PixelFilter {
 public:
  PixelFilter() = default;  // box, width 1
  // Rejects a width that is not finite or outside [kMinPixelFilterWidth, kMaxPixelFilterWidth].
  static Result<PixelFilter> create(PixelFilterKind kind, float width);
  static PixelFilter withDefaultWidth(PixelFilterKind kind);

  PixelFilterKind kind() const { return kind_; }
  float width() const { return width_; }
  float radius() const { return 0.5f * width_; }
  // The 1-D weight at x pixels from the centre. Zero for |x| > r (box: 1 up to and including
  // r, like OIIO). Evaluated in double so tables do not depend on float evaluation order.
  double weight(double x) const;
  // "mitchell:4": what parsePixelFilter reads back to the same filter.
  std::string toString() const;

 private:
  PixelFilter(PixelFilterKind kind, float width) : kind_(kind), width_(width) {}
  PixelFilterKind kind_ = PixelFilterKind::kBox;
  float width_ = 1.0f;
};

// Parses "NAME" or "NAME:WIDTH" (the --filter option and the job key). Errors name the text:
// "filter 'mitchel:4': unknown filter 'mitchel' (box, triangle, gaussian, mitchell,
// blackman-harris)".
Result<PixelFilter> parsePixelFilter(std::string_view text);

// Sub-pixel rows a slab renders above and below its own rows so that its pixels are final:
// ceil(S·(r − ½)), never negative (docs/rendering.md). REQUIRES: subpixels >= 1.
int guardSubpixelRows(const PixelFilter& filter, int subpixels);

}  // namespace slabfarm
