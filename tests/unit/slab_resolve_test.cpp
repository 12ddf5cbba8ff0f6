// Slab resolve: slabs bit-identical to the whole frame for every filter, S and slab height;
// agreement with a direct 2-D reference; constants, exact box coverage, hand-computed
// triangle weights; the rows a slab needs; errors.
#include "slabfarm/slab_resolve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace slabfarm {
namespace {

const char* const kFilters[] = {"box",   "triangle",         "gaussian", "mitchell",
                                "blackman-harris", "mitchell:6", "box:2",    "triangle:1.5"};

PixelFilter filterOf(const char* text) {
  Result<PixelFilter> f = parsePixelFilter(text);
  EXPECT_TRUE(f.ok()) << f.status().message();
  return f.ok() ? f.value() : PixelFilter();
}

SlabResolver resolverOf(const char* filter, int s, int w, int h) {
  Result<SlabResolver> r = SlabResolver::create(filterOf(filter), s, w, h);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return std::move(r).value();
}

// A frame of sub-pixels: (H·S) rows of (W·S) × C floats.
struct Frame {
  int w, h, s, c;
  std::vector<float> data;
  size_t rowFloats() const { return size_t(w) * size_t(s) * size_t(c); }
  float& at(int sx, int sy, int ch) { return data[size_t(sy) * rowFloats() + size_t(sx) * c + ch]; }
};

Frame randomFrame(int w, int h, int s, int c, uint32_t seed) {
  Frame f{w, h, s, c, std::vector<float>(size_t(w) * s * c * size_t(h) * s)};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(-0.5f, 4.0f);
  for (float& v : f.data) v = value(rng);
  return f;
}

std::vector<float> resolveRows(const SlabResolver& r, const Frame& f, int y0, int y1) {
  std::vector<float> out(size_t(y1 - y0) * f.w * f.c, -1.0f);
  const SubpixelSlab whole{f.data.data(), f.c, 0, f.h * f.s};
  const Status st = r.resolve(whole, y0, y1, out.data());
  EXPECT_TRUE(st.isOk()) << st.message();
  return out;
}

TEST(SlabResolve, SlabsAreBitIdenticalToTheWholeFrame) {
  constexpr int kW = 9, kH = 70, kC = 3;
  for (const char* filter : kFilters) {
    for (int s : {1, 2, 4}) {
      const Frame frame = randomFrame(kW, kH, s, kC, 11u + uint32_t(s));
      const SlabResolver r = resolverOf(filter, s, kW, kH);
      const std::vector<float> whole = resolveRows(r, frame, 0, kH);
      for (int height : {1, 7, 64, kH}) {
        for (int y0 = 0; y0 < kH; y0 += height) {
          const int y1 = std::min(y0 + height, kH);
          // The slab holds exactly the rows it renders, guard rows included, copied out of
          // the frame into a buffer of its own.
          const SubpixelRowRange rows = r.slabSubpixelRows(y0, y1);
          std::vector<float> slabData(frame.data.begin() + ptrdiff_t(rows.begin * frame.rowFloats()),
                                      frame.data.begin() + ptrdiff_t(rows.end * frame.rowFloats()));
          std::vector<float> pixels(size_t(y1 - y0) * kW * kC, -1.0f);
          const Status st =
              r.resolve({slabData.data(), kC, rows.begin, rows.count()}, y0, y1, pixels.data());
          ASSERT_TRUE(st.isOk()) << st.message();
          ASSERT_EQ(std::memcmp(pixels.data(), whole.data() + size_t(y0) * kW * kC,
                                pixels.size() * sizeof(float)),
                    0)
              << filter << " S " << s << " slab rows [" << y0 << ", " << y1 << ")";
        }
      }
    }
  }
}

TEST(SlabResolve, InterleavedChannelsEqualEachChannelAlone) {
  // The templated (C = 1..4) and generic (C > 4) paths sum in the same order.
  constexpr int kW = 7, kH = 6, kS = 3;
  for (int c : {2, 3, 4, 5}) {
    const Frame frame = randomFrame(kW, kH, kS, c, 5u);
    const SlabResolver r = resolverOf("mitchell", kS, kW, kH);
    const std::vector<float> all = resolveRows(r, frame, 0, kH);
    for (int ch = 0; ch < c; ++ch) {
      Frame single{kW, kH, kS, 1, {}};
      for (size_t i = size_t(ch); i < frame.data.size(); i += size_t(c)) {
        single.data.push_back(frame.data[i]);
      }
      const std::vector<float> one = resolveRows(r, single, 0, kH);
      for (size_t p = 0; p < one.size(); ++p) {
        ASSERT_EQ(one[p], all[p * size_t(c) + size_t(ch)]) << "C " << c << " channel " << ch;
      }
    }
  }
}

TEST(SlabResolve, MatchesADirectTwoDimensionalFilter) {
  // The reference: every sub-pixel of the frame weighted by f(x)·f(y) from the pixel centre,
  // in double, divided by the weight received (borders included).
  constexpr int kW = 6, kH = 5, kC = 2;
  for (const char* filter : kFilters) {
    for (int s : {1, 2, 3, 4}) {
      Frame frame = randomFrame(kW, kH, s, kC, 3u);
      const PixelFilter f = filterOf(filter);
      const SlabResolver r = resolverOf(filter, s, kW, kH);
      const std::vector<float> got = resolveRows(r, frame, 0, kH);
      for (int py = 0; py < kH; ++py) {
        for (int px = 0; px < kW; ++px) {
          for (int ch = 0; ch < kC; ++ch) {
            double sum = 0, weight = 0;
            for (int sy = 0; sy < kH * s; ++sy) {
              for (int sx = 0; sx < kW * s; ++sx) {
                const double wgt = f.weight((sx + 0.5) / s - (px + 0.5)) *
                                   f.weight((sy + 0.5) / s - (py + 0.5));
                sum += wgt * frame.at(sx, sy, ch);
                weight += wgt;
              }
            }
            const double expected = sum / weight;
            EXPECT_NEAR(got[(size_t(py) * kW + px) * kC + ch], expected,
                        2e-6 * (1 + std::fabs(expected)))
                << filter << " S " << s << " pixel " << px << "," << py;
          }
        }
      }
    }
  }
}

TEST(SlabResolve, WideRowsMatchASeparableReferenceAndSplitAlike) {
  // Rows wider than the resolver's accumulator chunk (2048 floats): W·S·C = 2760 here.
  constexpr int kW = 230, kH = 9, kS = 4, kC = 3;
  const Frame frame = randomFrame(kW, kH, kS, kC, 9u);
  for (const char* filter : {"mitchell", "gaussian"}) {
    const PixelFilter f = filterOf(filter);
    const SlabResolver r = resolverOf(filter, kS, kW, kH);
    const std::vector<float> whole = resolveRows(r, frame, 0, kH);
    // Reference in double: columns of each pixel row filtered vertically, then horizontally.
    for (int py = 0; py < kH; ++py) {
      std::vector<double> vertical(frame.rowFloats(), 0.0);
      double wy = 0;
      for (int sy = 0; sy < kH * kS; ++sy) {
        const double w = f.weight((sy + 0.5) / kS - (py + 0.5));
        wy += w;
        for (size_t i = 0; i < frame.rowFloats(); ++i) {
          vertical[i] += w * frame.data[size_t(sy) * frame.rowFloats() + i];
        }
      }
      for (int px = 0; px < kW; ++px) {
        for (int ch = 0; ch < kC; ++ch) {
          double sum = 0, wx = 0;
          for (int sx = 0; sx < kW * kS; ++sx) {
            const double w = f.weight((sx + 0.5) / kS - (px + 0.5));
            sum += w * vertical[size_t(sx) * kC + ch];
            wx += w;
          }
          const double expected = sum / (wx * wy);
          ASSERT_NEAR(whole[(size_t(py) * kW + px) * kC + ch], expected,
                      2e-6 * (1 + std::fabs(expected)))
              << filter << " pixel " << px << "," << py;
        }
      }
    }
    for (int height : {1, 4}) {
      for (int y0 = 0; y0 < kH; y0 += height) {
        const int y1 = std::min(y0 + height, kH);
        const SubpixelRowRange rows = r.slabSubpixelRows(y0, y1);
        std::vector<float> pixels(size_t(y1 - y0) * kW * kC);
        ASSERT_TRUE(r.resolve({frame.data.data() + size_t(rows.begin) * frame.rowFloats(), kC,
                               rows.begin, rows.count()},
                              y0, y1, pixels.data())
                        .isOk());
        ASSERT_EQ(std::memcmp(pixels.data(), whole.data() + size_t(y0) * kW * kC,
                              pixels.size() * sizeof(float)),
                  0)
            << filter << " rows [" << y0 << ", " << y1 << ")";
      }
    }
  }
}

TEST(SlabResolve, ConstantStaysConstantIncludingBorders) {
  constexpr int kW = 5, kH = 6, kC = 4;
  const float constant[kC] = {0.7f, 1.0f, 0.0f, 123.25f};
  float worst = 0;  // relative: a few ulps of float sums over up to 32 taps, twice
  for (const char* filter : kFilters) {
    for (int s = 1; s <= 8; ++s) {
      Frame frame{kW, kH, s, kC, std::vector<float>(size_t(kW) * s * kC * size_t(kH) * s)};
      for (size_t i = 0; i < frame.data.size(); ++i) frame.data[i] = constant[i % kC];
      const std::vector<float> got = resolveRows(resolverOf(filter, s, kW, kH), frame, 0, kH);
      for (size_t i = 0; i < got.size(); ++i) {
        const float c = constant[i % kC];
        worst = std::max(worst, std::fabs(got[i] - c) / std::max(c, 1.0f));
        ASSERT_NEAR(got[i], c, 1e-6f * std::fabs(c)) << filter << " S " << s << " at " << i;
      }
    }
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(SlabResolve, BoxAtFourGivesExactCoverageOfAHalfPlane) {
  constexpr int kS = 4, kW = 8, kH = 8;
  const SlabResolver r = resolverOf("box", kS, kW, kH);
  // Axis-aligned edge at x = e: a pixel whose centre is s from the edge is covered 0.5 + s.
  for (double e : {3.0, 3.25, 3.5, 3.75, 4.0}) {
    Frame frame{kW, kH, kS, 1, std::vector<float>(size_t(kW) * kS * size_t(kH) * kS)};
    for (int sy = 0; sy < kH * kS; ++sy) {
      for (int sx = 0; sx < kW * kS; ++sx) frame.at(sx, sy, 0) = (sx + 0.5) / kS < e ? 1.0f : 0.0f;
    }
    const std::vector<float> got = resolveRows(r, frame, 0, kH);
    for (int py = 0; py < kH; ++py) {
      for (int px = 0; px < kW; ++px) {
        const double expected = std::clamp(0.5 + (e - (px + 0.5)), 0.0, 1.0);
        ASSERT_EQ(got[size_t(py) * kW + px], float(expected)) << "edge " << e << " px " << px;
      }
    }
  }
  // A slanted edge: coverage is exactly the covered sub-pixel count over S².
  Frame frame{kW, kH, kS, 1, std::vector<float>(size_t(kW) * kS * size_t(kH) * kS)};
  for (int sy = 0; sy < kH * kS; ++sy) {
    for (int sx = 0; sx < kW * kS; ++sx) {
      const double x = (sx + 0.5) / kS, y = (sy + 0.5) / kS;
      frame.at(sx, sy, 0) = x + 0.37 * y < 5.1 ? 1.0f : 0.0f;
    }
  }
  const std::vector<float> got = resolveRows(r, frame, 0, kH);
  for (int py = 0; py < kH; ++py) {
    for (int px = 0; px < kW; ++px) {
      int covered = 0;
      for (int j = 0; j < kS; ++j) {
        for (int i = 0; i < kS; ++i) covered += frame.at(px * kS + i, py * kS + j, 0) != 0.0f;
      }
      EXPECT_EQ(got[size_t(py) * kW + px], float(covered) / 16.0f) << px << "," << py;
    }
  }
}

TEST(SlabResolve, TriangleOfOneBrightSubpixelHasHandComputedWeights) {
  // Triangle r = 1 at S = 2: taps t = -1..2 sit at x = -0.75, -0.25, 0.25, 0.75, weights
  // 0.25, 0.75, 0.75, 0.25, sum 2, normalised 1/8, 3/8, 3/8, 1/8.
  constexpr int kS = 2, kW = 10, kH = 10;
  const SlabResolver r = resolverOf("triangle", kS, kW, kH);
  EXPECT_EQ(r.guardRows(), 1);
  Frame frame{kW, kH, kS, 1, std::vector<float>(size_t(kW) * kS * size_t(kH) * kS, 0.0f)};
  frame.at(8, 11, 0) = 1.0f;  // sub-pixel column 0 of pixel 4, row 1 of pixel row 5
  std::vector<float> got = resolveRows(r, frame, 0, kH);
  for (int py = 0; py < kH; ++py) {
    for (int px = 0; px < kW; ++px) {
      // Column 8 is tap t = 0 of pixel 4 (3/8) and t = 2 of pixel 3 (1/8); row 11 is t = 1 of
      // pixel row 5 (3/8) and t = -1 of pixel row 6 (1/8).
      const float wx = px == 4 ? 0.375f : px == 3 ? 0.125f : 0.0f;
      const float wy = py == 5 ? 0.375f : py == 6 ? 0.125f : 0.0f;
      EXPECT_EQ(got[size_t(py) * kW + px], wx * wy) << px << "," << py;
    }
  }
  // At the corner, taps t = -1 of pixel 0 fall outside the frame: its weights 0.75, 0.75, 0.25
  // are divided by 1.75. Sub-pixel (1, 0) is t = 1 of pixel column 0 (3/7) and t = -1 of
  // column 1 (1/8, not clipped); row 0 is t = 0 of pixel row 0 (3/7), t = -2 of row 1 (none).
  std::fill(frame.data.begin(), frame.data.end(), 0.0f);
  frame.at(1, 0, 0) = 1.0f;
  got = resolveRows(r, frame, 0, kH);
  EXPECT_NEAR(got[0], (3.0 / 7.0) * (3.0 / 7.0), 1e-7);
  EXPECT_NEAR(got[1], (1.0 / 8.0) * (3.0 / 7.0), 1e-7);
  EXPECT_EQ(got[kW], 0.0f);
  EXPECT_EQ(got[2], 0.0f);
}

TEST(SlabResolve, SlabRowsAreGuardedAndCoverWhatPixelsNeed) {
  constexpr int kH = 20;
  for (const char* filter : kFilters) {
    for (int s = 1; s <= 8; ++s) {
      const SlabResolver r = resolverOf(filter, s, 4, kH);
      const int g = guardSubpixelRows(filterOf(filter), s);
      EXPECT_EQ(r.guardRows(), g);
      for (int y0 = 0; y0 < kH; y0 += 3) {
        for (int y1 = y0 + 1; y1 <= kH; y1 += 4) {
          const SubpixelRowRange slab = r.slabSubpixelRows(y0, y1);
          EXPECT_EQ(slab.begin, std::max(0, y0 * s - g));
          EXPECT_EQ(slab.end, std::min(kH * s, y1 * s + g));
          const SubpixelRowRange need = r.neededSubpixelRows(y0, y1);
          EXPECT_GE(need.begin, slab.begin) << filter << " S " << s;
          EXPECT_LE(need.end, slab.end) << filter << " S " << s;
        }
      }
    }
  }
  // The box reads exactly its own rows.
  const SlabResolver box = resolverOf("box", 4, 4, kH);
  EXPECT_EQ(box.neededSubpixelRows(3, 5).begin, 12);
  EXPECT_EQ(box.neededSubpixelRows(3, 5).end, 20);
}

TEST(SlabResolve, ErrorsNameWhatDoesNotFit) {
  const SlabResolver r = resolverOf("mitchell", 4, 8, 10);  // 6 guard rows
  std::vector<float> data(size_t(8) * 4 * 40, 0.0f), out(size_t(8) * 10, 0.0f);
  const Status missing = r.resolve({data.data(), 1, 10, 20}, 3, 5, out.data());
  EXPECT_EQ(missing.message(),
            "resolve: slab sub-pixel rows [10, 30) do not cover rows [6, 26) that pixel rows "
            "[3, 5) need");
  EXPECT_FALSE(r.resolve({data.data(), 1, 0, 40}, 4, 4, out.data()).isOk());
  EXPECT_FALSE(r.resolve({data.data(), 1, 0, 40}, -1, 2, out.data()).isOk());
  EXPECT_FALSE(r.resolve({data.data(), 1, 0, 40}, 9, 11, out.data()).isOk());
  EXPECT_EQ(r.resolve({data.data(), 0, 0, 40}, 0, 1, out.data()).message(),
            "resolve: 0 channels");
  EXPECT_FALSE(r.resolve({nullptr, 1, 0, 40}, 0, 1, out.data()).isOk());
  EXPECT_TRUE(r.resolve({data.data(), 1, 0, 40}, 0, 10, out.data()).isOk());

  Result<SlabResolver> badS = SlabResolver::create(PixelFilter(), 9, 8, 8);
  ASSERT_FALSE(badS.ok());
  EXPECT_EQ(badS.status().message(), "resolve: subpixels 9 out of range 1..8");
  Result<SlabResolver> badSize = SlabResolver::create(PixelFilter(), 2, 0, 8);
  ASSERT_FALSE(badSize.ok());
  EXPECT_EQ(badSize.status().message(), "resolve: frame size 0x8 out of range 1..300000");
}

}  // namespace
}  // namespace slabfarm
