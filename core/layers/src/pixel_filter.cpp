// Pixel filter formulas (docs/anti-aliasing.md, matching OpenImageIO 2.4's filter.cpp).
#include "slabfarm/pixel_filter.h"

#include <charconv>
#include <cmath>

namespace slabfarm {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct KindName {
  PixelFilterKind kind;
  const char* name;
  float defaultWidth;  // OIIO's recommended width (Filter2D::get_filterdesc)
};

constexpr KindName kKinds[] = {
    {PixelFilterKind::kBox, "box", 1.0f},
    {PixelFilterKind::kTriangle, "triangle", 2.0f},
    {PixelFilterKind::kGaussian, "gaussian", 3.0f},
    {PixelFilterKind::kMitchell, "mitchell", 4.0f},
    {PixelFilterKind::kBlackmanHarris, "blackman-harris", 3.0f},
};

const KindName& entry(PixelFilterKind kind) {
  for (const KindName& k : kKinds) {
    if (k.kind == kind) return k;
  }
  return kKinds[0];
}

// Shortest text that reads back to the same float ("4", "2.5").
std::string formatWidth(float w) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, w);
  return std::string(buf, r.ptr);
}

// Mitchell–Netravali with B = C = 1/3 on the paper's [-2, 2] domain.
double mitchellCubic(double t) {
  constexpr double B = 1.0 / 3.0, C = 1.0 / 3.0;
  t = std::fabs(t);
  const double t2 = t * t, t3 = t2 * t;
  if (t < 1.0) return ((12 - 9 * B - 6 * C) * t3 + (-18 + 12 * B + 6 * C) * t2 + (6 - 2 * B)) / 6;
  if (t < 2.0) {
    return ((-B - 6 * C) * t3 + (6 * B + 30 * C) * t2 + (-12 * B - 48 * C) * t + (8 * B + 24 * C)) /
           6;
  }
  return 0.0;
}

}  // namespace

const char* pixelFilterKindName(PixelFilterKind kind) { return entry(kind).name; }

float defaultPixelFilterWidth(PixelFilterKind kind) { return entry(kind).defaultWidth; }

Result<PixelFilter> PixelFilter::create(PixelFilterKind kind, float width) {
  if (!std::isfinite(width) || width < kMinPixelFilterWidth || width > kMaxPixelFilterWidth) {
    return Status::invalidArgument(std::string("filter ") + pixelFilterKindName(kind) +
                                   ": width " + formatWidth(width) + " out of range [" +
                                   formatWidth(kMinPixelFilterWidth) + ", " +
                                   formatWidth(kMaxPixelFilterWidth) + "] pixels");
  }
  return PixelFilter(kind, width);
}

PixelFilter PixelFilter::withDefaultWidth(PixelFilterKind kind) {
  return PixelFilter(kind, defaultPixelFilterWidth(kind));
}

double PixelFilter::weight(double x) const {
  const double r = 0.5 * double(width_);
  const double ax = std::fabs(x);
  switch (kind_) {
    case PixelFilterKind::kBox:
      return ax <= r ? 1.0 : 0.0;
    case PixelFilterKind::kTriangle:
      return ax < r ? 1.0 - ax / r : 0.0;
    case PixelFilterKind::kGaussian: {
      const double t = ax / r;  // OIIO: exp(-2 t²), sigma = r/2, cut at t = 1
      return t < 1.0 ? std::exp(-2.0 * t * t) : 0.0;
    }
    case PixelFilterKind::kMitchell:
      return ax <= r ? mitchellCubic(2.0 * ax / r) : 0.0;
    case PixelFilterKind::kBlackmanHarris: {
      if (ax > r) return 0.0;
      const double u = (ax / r + 1.0) * 0.5;  // the window on [0, 1], symmetric about 1/2
      return 0.35875 - 0.48829 * std::cos(2 * kPi * u) + 0.14128 * std::cos(4 * kPi * u) -
             0.01168 * std::cos(6 * kPi * u);
    }
  }
  return 0.0;
}

std::string PixelFilter::toString() const {
  return std::string(pixelFilterKindName(kind_)) + ":" + formatWidth(width_);
}

Result<PixelFilter> parsePixelFilter(std::string_view text) {
  const std::string quoted = "filter '" + std::string(text) + "'";
  const size_t colon = text.find(':');
  const std::string_view name = text.substr(0, colon);
  const KindName* found = nullptr;
  for (const KindName& k : kKinds) {
    if (name == k.name) found = &k;
  }
  if (found == nullptr) {
    std::string known;
    for (const KindName& k : kKinds) known += std::string(known.empty() ? "" : ", ") + k.name;
    return Status::invalidArgument(quoted + ": unknown filter '" + std::string(name) + "' (" +
                                   known + ")");
  }
  if (colon == std::string_view::npos) return PixelFilter::withDefaultWidth(found->kind);

  const std::string_view widthText = text.substr(colon + 1);
  float width = 0;
  const auto parsed = std::from_chars(widthText.data(), widthText.data() + widthText.size(), width);
  if (widthText.empty() || parsed.ec != std::errc() ||
      parsed.ptr != widthText.data() + widthText.size()) {
    return Status::invalidArgument(quoted + ": width '" + std::string(widthText) +
                                   "' is not a number");
  }
  Result<PixelFilter> filter = PixelFilter::create(found->kind, width);
  if (!filter.ok()) {
    return Status::invalidArgument(quoted + ": width " + std::string(widthText) +
                                   " out of range [" + formatWidth(kMinPixelFilterWidth) + ", " +
                                   formatWidth(kMaxPixelFilterWidth) + "] pixels");
  }
  return filter;
}

int guardSubpixelRows(const PixelFilter& filter, int subpixels) {
  const double rows = std::ceil(double(subpixels) * (double(filter.radius()) - 0.5));
  return rows > 0 ? int(rows) : 0;
}

}  // namespace slabfarm
