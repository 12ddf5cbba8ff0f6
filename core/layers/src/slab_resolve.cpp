// Slab resolve: separable filtering of sub-pixel rows into pixels with precomputed tables.
#include "slabfarm/slab_resolve.h"

#include <algorithm>
#include <string>

namespace slabfarm {
namespace {

constexpr int kMaxFrameSide = 300000;  // PSB's limit
constexpr size_t kBlock = 8;           // fixed-length inner loops: GCC -O2 vectorises them
constexpr size_t kChunk = 2048;        // floats of the vertical accumulator kept in L1 (8 KiB)

std::string range(int a, int b) { return "[" + std::to_string(a) + ", " + std::to_string(b) + ")"; }

// v = w * row. The blocked loop is replaced whole by vector code; the tail is scalar. Which
// elements are in the tail depends on their index in the row only, never on the slab.
void scaleRow(float* __restrict v, const float* __restrict row, float w, size_t n) {
  size_t i = 0;
  for (; i + kBlock <= n; i += kBlock) {
    for (size_t j = 0; j < kBlock; ++j) v[i + j] = w * row[i + j];
  }
  for (; i < n; ++i) v[i] = w * row[i];
}

// v += w * row.
void addRow(float* __restrict v, const float* __restrict row, float w, size_t n) {
  size_t i = 0;
  for (; i + kBlock <= n; i += kBlock) {
    for (size_t j = 0; j < kBlock; ++j) v[i + j] += w * row[i + j];
  }
  for (; i < n; ++i) v[i] += w * row[i];
}

// One pixel row from its vertically filtered sub-pixel row v, for C known at compile time.
// Summation per channel: taps in ascending order, as in the generic version below.
template <int C>
void filterColumns(const float* __restrict v, const int32_t* first, const int32_t* count,
                   const int32_t* offset, const float* weights, int width,
                   float* __restrict out) {
  for (int p = 0; p < width; ++p) {
    const float* w = weights + offset[p];
    const float* src = v + size_t(first[p]) * C;
    float acc[C];
    for (int c = 0; c < C; ++c) acc[c] = w[0] * src[c];
    for (int u = 1; u < count[p]; ++u) {
      for (int c = 0; c < C; ++c) acc[c] += w[u] * src[size_t(u) * C + c];
    }
    for (int c = 0; c < C; ++c) out[size_t(p) * C + c] = acc[c];
  }
}

void filterColumnsGeneric(const float* __restrict v, int channels, const int32_t* first,
                          const int32_t* count, const int32_t* offset, const float* weights,
                          int width, float* __restrict out) {
  const size_t C = size_t(channels);
  for (int p = 0; p < width; ++p) {
    const float* w = weights + offset[p];
    const float* src = v + size_t(first[p]) * C;
    for (size_t c = 0; c < C; ++c) {
      float acc = w[0] * src[c];
      for (int u = 1; u < count[p]; ++u) acc += w[u] * src[size_t(u) * C + c];
      out[size_t(p) * C + c] = acc;
    }
  }
}

}  // namespace

Result<SlabResolver::AxisTaps> SlabResolver::buildAxis(const PixelFilter& filter, int subpixels,
                                                       int pixels, int guard) {
  AxisTaps axis;
  axis.first.resize(size_t(pixels));
  axis.count.resize(size_t(pixels));
  axis.offset.resize(size_t(pixels));
  const int total = pixels * subpixels;
  std::vector<double> raw;
  std::vector<float> table;
  int lastOffset = -1;
  for (int p = 0; p < pixels; ++p) {
    // Taps t in [-g, S + g) around the pixel, clipped to the frame; weights depend on t
    // only, so every interior pixel gets the same table.
    const int base = p * subpixels;
    int begin = std::max(base - guard, 0);
    int end = std::min(base + subpixels + guard, total);
    raw.clear();
    for (int k = begin; k < end; ++k) {
      const double x = (double(k - base) + 0.5) / double(subpixels) - 0.5;
      raw.push_back(filter.weight(x));
    }
    // Trim zero taps at both ends: they cost time and would widen the rows a slab needs.
    size_t lo = 0, hi = raw.size();
    while (lo < hi && raw[lo] == 0.0) ++lo;
    while (hi > lo && raw[hi - 1] == 0.0) --hi;
    double sum = 0;
    for (size_t i = lo; i < hi; ++i) sum += raw[i];
    if (!(sum > 0)) {
      return Status::invalidArgument("resolve: filter " + filter.toString() + " gives pixel " +
                                     std::to_string(p) + " no weight at " +
                                     std::to_string(subpixels) + " sub-pixels");
    }
    table.clear();
    size_t peak = lo;
    for (size_t i = lo; i < hi; ++i) {
      table.push_back(float(raw[i] / sum));
      if (raw[i] > raw[peak]) peak = i;
    }
    // Give the rounding residue of the float weights to the largest one, so they sum to 1 as
    // nearly as floats can and a constant image stays constant.
    double floatSum = 0;
    for (float w : table) floatSum += double(w);
    table[peak - lo] = float(double(table[peak - lo]) + (1.0 - floatSum));
    begin += int(lo);
    end = begin + int(hi - lo);

    // Interior pixels repeat the previous table: share it.
    const bool same =
        lastOffset >= 0 && int(table.size()) == axis.count[size_t(p - 1)] &&
        std::equal(table.begin(), table.end(), axis.weights.begin() + lastOffset);
    if (!same) {
      lastOffset = int(axis.weights.size());
      axis.weights.insert(axis.weights.end(), table.begin(), table.end());
    }
    axis.first[size_t(p)] = begin;
    axis.count[size_t(p)] = end - begin;
    axis.offset[size_t(p)] = lastOffset;
  }
  return axis;
}

Result<SlabResolver> SlabResolver::create(const PixelFilter& filter, int subpixels,
                                          int frameWidth, int frameHeight) {
  if (subpixels < 1 || subpixels > 8) {
    return Status::invalidArgument("resolve: subpixels " + std::to_string(subpixels) +
                                   " out of range 1..8");
  }
  if (frameWidth < 1 || frameHeight < 1 || frameWidth > kMaxFrameSide ||
      frameHeight > kMaxFrameSide) {
    return Status::invalidArgument("resolve: frame size " + std::to_string(frameWidth) + "x" +
                                   std::to_string(frameHeight) + " out of range 1.." +
                                   std::to_string(kMaxFrameSide));
  }
  SlabResolver r;
  r.filter_ = filter;
  r.s_ = subpixels;
  r.width_ = frameWidth;
  r.height_ = frameHeight;
  r.guard_ = guardSubpixelRows(filter, subpixels);
  Result<AxisTaps> rows = buildAxis(filter, subpixels, frameHeight, r.guard_);
  if (!rows.ok()) return rows.status();
  Result<AxisTaps> columns = buildAxis(filter, subpixels, frameWidth, r.guard_);
  if (!columns.ok()) return columns.status();
  r.rows_ = std::move(rows).value();
  r.columns_ = std::move(columns).value();
  return r;
}

SubpixelRowRange SlabResolver::slabSubpixelRows(int y0, int y1) const {
  return {std::max(y0 * s_ - guard_, 0), std::min(y1 * s_ + guard_, height_ * s_)};
}

SubpixelRowRange SlabResolver::neededSubpixelRows(int y0, int y1) const {
  SubpixelRowRange need{rows_.first[size_t(y0)], rows_.first[size_t(y0)]};
  for (int y = y0; y < y1; ++y) {
    need.begin = std::min(need.begin, rows_.first[size_t(y)]);
    need.end = std::max(need.end, rows_.first[size_t(y)] + rows_.count[size_t(y)]);
  }
  return need;
}

Status SlabResolver::resolve(const SubpixelSlab& slab, int y0, int y1, float* pixels) const {
  if (y0 < 0 || y1 > height_ || y0 >= y1) {
    return Status::invalidArgument("resolve: pixel rows " + range(y0, y1) +
                                   " not a non-empty part of " + range(0, height_));
  }
  if (slab.channels < 1) {
    return Status::invalidArgument("resolve: " + std::to_string(slab.channels) + " channels");
  }
  if (slab.rows < 0 || (slab.rows > 0 && slab.data == nullptr) || pixels == nullptr) {
    return Status::invalidArgument("resolve: no sub-pixel data or no pixel buffer");
  }
  const SubpixelRowRange need = neededSubpixelRows(y0, y1);
  if (slab.firstRow > need.begin || slab.firstRow + slab.rows < need.end) {
    return Status::invalidArgument("resolve: slab sub-pixel rows " +
                                   range(slab.firstRow, slab.firstRow + slab.rows) +
                                   " do not cover rows " + range(need.begin, need.end) +
                                   " that pixel rows " + range(y0, y1) + " need");
  }

  const size_t channels = size_t(slab.channels);
  const size_t rowFloats = size_t(width_) * size_t(s_) * channels;
  std::vector<float> vertical(rowFloats);  // one scratch row per call, reused for every row
  const AxisTaps& cx = columns_;
  for (int y = y0; y < y1; ++y) {
    const size_t ty = size_t(y);
    const float* w = rows_.weights.data() + rows_.offset[ty];
    const float* src = slab.data + size_t(rows_.first[ty] - slab.firstRow) * rowFloats;
    // In chunks, so the accumulator stays in L1 while the taps' rows stream past it. The
    // order of the taps per element is the same either way.
    for (size_t c0 = 0; c0 < rowFloats; c0 += kChunk) {
      const size_t n = std::min(kChunk, rowFloats - c0);
      scaleRow(vertical.data() + c0, src + c0, w[0], n);
      for (int t = 1; t < rows_.count[ty]; ++t) {
        addRow(vertical.data() + c0, src + size_t(t) * rowFloats + c0, w[t], n);
      }
    }
    float* out = pixels + size_t(y - y0) * size_t(width_) * channels;
    const int32_t *first = cx.first.data(), *count = cx.count.data(), *offset = cx.offset.data();
    const float* weights = cx.weights.data();
    switch (slab.channels) {
      case 1: filterColumns<1>(vertical.data(), first, count, offset, weights, width_, out); break;
      case 2: filterColumns<2>(vertical.data(), first, count, offset, weights, width_, out); break;
      case 3: filterColumns<3>(vertical.data(), first, count, offset, weights, width_, out); break;
      case 4: filterColumns<4>(vertical.data(), first, count, offset, weights, width_, out); break;
      default:
        filterColumnsGeneric(vertical.data(), slab.channels, first, count, offset, weights,
                             width_, out);
    }
  }
  return Status::ok();
}

}  // namespace slabfarm
