// Sample sequence: purity (same address -> same number), sensitivity to every input,
// uniformity and independence statistics at a fixed seed, stratification and permutations.
#include "slabfarm/sample_sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <set>
#include <vector>

namespace slabfarm {
namespace {

constexpr uint64_t kSeed = 20240611;

// The chi-square value a correct generator exceeds with probability 1e-4 (Wilson–Hilferty).
double chiSquareLimit(int df) {
  const double z = 3.719, k = 2.0 / (9.0 * df);
  return df * std::pow(1.0 - k + z * std::sqrt(k), 3.0);
}

double chiSquare(const std::vector<int>& counts, double expected) {
  double chi = 0;
  for (int c : counts) chi += (c - expected) * (c - expected) / expected;
  return chi;
}

// Pearson correlation of two equally long series.
double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= double(a.size());
  mb /= double(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

SampleSequence sequence(int s, int32_t frame = 3, uint64_t seed = kSeed) {
  Result<SampleSequence> r = SampleSequence::create(seed, frame, s);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.value();
}

TEST(SampleSequence, SameAddressSameNumberInAnyOrder) {
  const SampleSequence a = sequence(4), b = sequence(4);
  // Walk the sub-pixels in two different orders, as two slab splits or threads would.
  std::vector<float> forward, backward;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 40; ++x) forward.push_back(a.at(x, y).uniform(kDimLight, 2, 5));
  }
  for (int y = 39; y >= 0; --y) {
    for (int x = 39; x >= 0; --x) backward.push_back(b.at(x, y).uniform(kDimLight, 2, 5));
  }
  for (size_t i = 0; i < forward.size(); ++i) {
    EXPECT_EQ(forward[i], backward[forward.size() - 1 - i]) << i;
  }
  // The one-call form and the sub-pixel count do not change a plain uniform.
  for (int s : {1, 3, 8}) {
    EXPECT_EQ(sequence(s).at(17, 29).uniform(kDimGlossy, 1, 0),
              sampleUniform(kSeed, 3, 17, 29, kDimGlossy, 1, 0));
  }
}

TEST(SampleSequence, PinnedValues) {
  // Every render depends on these numbers: a change here changes every output byte.
  EXPECT_EQ(sampleUniform(0, 0, 0, 0, 0), 0x1.957a7p-4f);
  EXPECT_EQ(sampleUniform(kSeed, 7, 1919, 1079, kDimShutterTime, 0, 0), 0x1.6ed24p-6f);
  EXPECT_EQ(sampleUniform(kSeed, -1, 5, 6, kDimLight, 3, 12), 0x1.ad075p-1f);
  EXPECT_EQ(sequence(4, 1).at(10, 11).stratified(kDimShutterTime), 0x1.fc2046p-1f);
}

TEST(SampleSequence, EveryInputChangesTheNumber) {
  // A changed input must give an unrelated number; equal by chance has probability 2^-24.
  int equal = 0, trials = 0;
  for (int i = 0; i < 2000; ++i) {
    const int32_t x = i % 97, y = i / 97;
    const float base = sampleUniform(kSeed, 1, x, y, kDimLens, 1, 0);
    const float changed[] = {
        sampleUniform(kSeed + 1, 1, x, y, kDimLens, 1, 0),
        sampleUniform(kSeed, 2, x, y, kDimLens, 1, 0),
        sampleUniform(kSeed, 1, x + 1, y, kDimLens, 1, 0),
        sampleUniform(kSeed, 1, x, y + 1, kDimLens, 1, 0),
        sampleUniform(kSeed, 1, y, x, kDimLens, 1, 0),
        sampleUniform(kSeed, 1, x, y, kDimLens + 1, 1, 0),
        sampleUniform(kSeed, 1, x, y, kDimLens, 2, 0),
        sampleUniform(kSeed, 1, x, y, kDimLens, 1, 1),
    };
    for (size_t k = 0; k < std::size(changed); ++k) {
      if (k == 4 && x == y) continue;  // swapping equal coordinates changes nothing
      equal += changed[k] == base;
      ++trials;
    }
  }
  EXPECT_LE(equal, 2) << "of " << trials;
}

TEST(SampleSequence, RangeAndResolution) {
  const SampleSequence seq = sequence(2);
  for (int i = 0; i < 10000; ++i) {
    const float u = seq.at(i % 100, i / 100).uniform(kDimFirstFree + uint32_t(i % 7));
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    ASSERT_EQ(u * 16777216.0f, std::floor(u * 16777216.0f)) << "not a multiple of 2^-24";
  }
  EXPECT_EQ(unitFloatFromBits(~0ULL), 1.0f - 0x1p-24f);
  EXPECT_EQ(unitFloatFromBits(0), 0.0f);
}

TEST(SampleSequence, MeanAndChiSquareOverASubpixelGrid) {
  const SampleSequence seq = sequence(4);
  constexpr int kSide = 256, kBins = 16;
  const int n = kSide * kSide;
  for (uint32_t dim : {uint32_t(kDimPixelJitter), uint32_t(kDimShutterTime), uint32_t(kDimFirstFree)}) {
    for (uint32_t bounce : {0u, 5u}) {
      std::vector<int> bins(kBins, 0);
      double sum = 0;
      for (int y = 0; y < kSide; ++y) {
        for (int x = 0; x < kSide; ++x) {
          const float u = seq.at(x, y).uniform(dim, bounce);
          sum += u;
          ++bins[size_t(u * kBins)];
        }
      }
      const double sigma = std::sqrt(1.0 / 12.0 / n);
      EXPECT_NEAR(sum / n, 0.5, 5 * sigma) << "dim " << dim << " bounce " << bounce;
      EXPECT_LT(chiSquare(bins, double(n) / kBins), chiSquareLimit(kBins - 1))
          << "dim " << dim << " bounce " << bounce;
    }
  }
}

TEST(SampleSequence, NoCorrelationBetweenNeighboursDimensionsFramesAndSeeds) {
  const SampleSequence seq = sequence(4, 3), nextFrame = sequence(4, 4),
                       otherSeed = sequence(4, 3, kSeed + 1);
  constexpr int kSide = 256;
  std::vector<double> u, right, below, dim1, bounce1, index1, frame, seed;
  std::vector<int> pairBins(64, 0);  // (u, right) jointly in an 8x8 grid
  for (int y = 0; y < kSide; ++y) {
    for (int x = 0; x < kSide; ++x) {
      const SubpixelSamples s = seq.at(x, y);
      u.push_back(s.uniform(kDimLight));
      right.push_back(seq.at(x + 1, y).uniform(kDimLight));
      below.push_back(seq.at(x, y + 1).uniform(kDimLight));
      dim1.push_back(s.uniform(kDimLight + 1));
      bounce1.push_back(s.uniform(kDimLight, 1));
      index1.push_back(s.uniform(kDimLight, 0, 1));
      frame.push_back(nextFrame.at(x, y).uniform(kDimLight));
      seed.push_back(otherSeed.at(x, y).uniform(kDimLight));
      ++pairBins[size_t(u.back() * 8) * 8 + size_t(right.back() * 8)];
    }
  }
  const double limit = 5.0 / kSide;  // 5 sigma of a correlation over kSide² pairs
  EXPECT_LT(std::fabs(correlation(u, right)), limit);
  EXPECT_LT(std::fabs(correlation(u, below)), limit);
  EXPECT_LT(std::fabs(correlation(u, dim1)), limit);
  EXPECT_LT(std::fabs(correlation(u, bounce1)), limit);
  EXPECT_LT(std::fabs(correlation(u, index1)), limit);
  EXPECT_LT(std::fabs(correlation(u, frame)), limit);
  EXPECT_LT(std::fabs(correlation(u, seed)), limit);
  EXPECT_LT(chiSquare(pairBins, kSide * kSide / 64.0), chiSquareLimit(63));
  // The two components of a 2-D sample are independent too.
  std::vector<double> cu, cv;
  for (int i = 0; i < kSide * kSide; ++i) {
    const Sample2 p = seq.at(i % kSide, i / kSide).uniform2(kDimGlossy);
    cu.push_back(p.u);
    cv.push_back(p.v);
  }
  EXPECT_LT(std::fabs(correlation(cu, cv)), limit);
}

TEST(PermuteIndex, IsABijectionThatDependsOnTheKey) {
  for (uint32_t n = 1; n <= 70; ++n) {
    for (uint32_t key : {0u, 1u, 0xdeadbeefu, 0x12345678u}) {
      std::set<uint32_t> seen;
      for (uint32_t i = 0; i < n; ++i) {
        const uint32_t p = permuteIndex(i, n, key);
        ASSERT_LT(p, n);
        seen.insert(p);
      }
      ASSERT_EQ(seen.size(), n) << "n " << n << " key " << key;
    }
  }
  // Different keys give different permutations of 16 (the S = 4 strata) almost always.
  std::set<std::vector<uint32_t>> distinct;
  for (uint32_t key = 0; key < 200; ++key) {
    std::vector<uint32_t> perm;
    for (uint32_t i = 0; i < 16; ++i) perm.push_back(permuteIndex(i, 16, key * 0x9e3779b9u));
    distinct.insert(perm);
  }
  EXPECT_GE(distinct.size(), 195u);
}

TEST(SampleSequence, StratifiedCoversEveryStratumOncePerPixel) {
  for (int s = 1; s <= 8; ++s) {
    const SampleSequence seq = sequence(s);
    const uint32_t n = uint32_t(s * s);
    for (int py : {0, 3}) {
      for (int px : {0, 1, 250}) {
        std::set<uint32_t> strata1, cells2, lens, light;
        for (int j = 0; j < s; ++j) {
          for (int i = 0; i < s; ++i) {
            const SubpixelSamples sub = seq.at(px * s + i, py * s + j);
            const float t = sub.stratified(kDimShutterTime);
            ASSERT_GE(t, 0.0f);
            ASSERT_LT(t, 1.0f);
            strata1.insert(uint32_t(t * float(n)));
            const Sample2 g = sub.glossy(2);
            ASSERT_LT(g.u, 1.0f);
            ASSERT_LT(g.v, 1.0f);
            cells2.insert(uint32_t(g.u * float(s)) + uint32_t(s) * uint32_t(g.v * float(s)));
            const Sample2 l = sub.lens(), li = sub.light(7);
            lens.insert(uint32_t(l.u * float(s)) + uint32_t(s) * uint32_t(l.v * float(s)));
            light.insert(uint32_t(li.u * float(s)) + uint32_t(s) * uint32_t(li.v * float(s)));
          }
        }
        EXPECT_EQ(strata1.size(), n) << "S " << s;
        EXPECT_EQ(cells2.size(), n) << "S " << s;
        EXPECT_EQ(lens.size(), n) << "S " << s;
        EXPECT_EQ(light.size(), n) << "S " << s;
      }
    }
  }
}

TEST(SampleSequence, DimensionsGetTheirOwnStratumPermutation) {
  // Padding: the lens and light strata of a sub-pixel must not be locked together, or the
  // pixel would sample only S² of the S⁴ lens-light cell pairs.
  const SampleSequence seq = sequence(4);
  int samePermutation = 0;
  for (int p = 0; p < 100; ++p) {
    bool same = true;
    for (int j = 0; j < 4; ++j) {
      for (int i = 0; i < 4; ++i) {
        const SubpixelSamples sub = seq.at(p * 4 + i, j);
        const Sample2 a = sub.lens(), b = sub.light(0);
        same = same && int(a.u * 4) == int(b.u * 4) && int(a.v * 4) == int(b.v * 4);
      }
    }
    samePermutation += same;
  }
  EXPECT_LE(samePermutation, 1);
}

TEST(SampleSequence, FilmPositionAndShutterTime) {
  const SampleSequence seq = sequence(4);
  const SubpixelSamples s = seq.at(13, 6);
  const Sample2 centre = s.filmPosition(SubpixelJitter::kCentre);
  EXPECT_EQ(centre.u, 13.5f / 4);
  EXPECT_EQ(centre.v, 6.5f / 4);
  double meanTime = 0;
  constexpr int kN = 4096;
  for (int i = 0; i < kN; ++i) {
    const SubpixelSamples sub = seq.at(i % 64, i / 64);
    const Sample2 j = sub.filmPosition(SubpixelJitter::kStratified);
    ASSERT_GE(j.u, float(sub.x()) / 4);
    ASSERT_LE(j.u, float(sub.x() + 1) / 4);
    ASSERT_GE(j.v, float(sub.y()) / 4);
    ASSERT_LE(j.v, float(sub.y() + 1) / 4);
    const float t = sub.shutterTime(0.25f, 0.75f);
    ASSERT_GE(t, 0.25f);
    ASSERT_LE(t, 0.75f);
    meanTime += t;
  }
  EXPECT_NEAR(meanTime / kN, 0.5, 0.01);
  EXPECT_EQ(s.shutterTime(0.4f, 0.4f), 0.4f);  // a closed shutter is an instant
}

TEST(SampleSequence, RejectsSubpixelCountsOutsideOneToEight) {
  for (int s : {0, -1, 9}) {
    Result<SampleSequence> r = SampleSequence::create(kSeed, 0, s);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("subpixels " + std::to_string(s)), std::string::npos)
        << r.status().message();
  }
}

}  // namespace
}  // namespace slabfarm
