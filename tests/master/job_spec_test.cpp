// validateJobSpec: each rule's one-line error, and a good spec passing.
#include "job_spec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace slabfarm::master {
namespace {

JobSpec goodSpec() {
  JobSpec spec;
  spec.frames = {{1, {{0, 32, 2.0}, {32, 64, 1.0}}}, {2, {{0, 64, 0.0}}}};
  spec.shaders = {{"glow", {}, {}}};
  return spec;
}

std::string error(const JobSpec& spec) {
  Status s = validateJobSpec(spec);
  EXPECT_FALSE(s.isOk());
  return s.message();
}

TEST(JobSpec, GoodSpecPasses) { EXPECT_TRUE(validateJobSpec(goodSpec()).isOk()); }

TEST(JobSpec, EachRuleHasItsError) {
  JobSpec spec = goodSpec();
  spec.frames.clear();
  EXPECT_EQ(error(spec), "job: no frames");

  spec = goodSpec();
  spec.frames[1].frame = 1;
  EXPECT_EQ(error(spec), "job: frame 1: listed twice");

  spec = goodSpec();
  spec.frames[1].slabs.clear();
  EXPECT_EQ(error(spec), "job: frame 2: no slabs");

  spec = goodSpec();
  spec.frames[0].slabs[1] = {64, 32, 1.0};
  EXPECT_EQ(error(spec), "job: frame 1 slab 1: rows [64, 32): empty");

  spec = goodSpec();
  spec.frames[0].slabs[1] = {40, 64, 1.0};
  EXPECT_EQ(error(spec), "job: frame 1 slab 1: rows [40, 64): must start at row 32");

  spec = goodSpec();
  spec.frames[1].slabs[0] = {8, 64, 1.0};
  EXPECT_EQ(error(spec), "job: frame 2 slab 0: rows [8, 64): must start at row 0");

  spec = goodSpec();
  spec.frames[0].slabs[0].cost = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error(spec), "job: frame 1 slab 0: cost nan: must be finite and >= 0");

  spec = goodSpec();
  spec.frames[0].slabs[0].cost = -1;
  EXPECT_EQ(error(spec), "job: frame 1 slab 0: cost -1.000000: must be finite and >= 0");

  spec = goodSpec();
  spec.shaders.push_back({"", {}, {}});
  EXPECT_EQ(error(spec), "job: shader 1: empty name");

  spec = goodSpec();
  spec.shaders.push_back({"glow", {1}, {}});
  EXPECT_EQ(error(spec), "job: shader 'glow': listed twice");
}

// Messages name shaders by the first 4 bytes of their hash (core's shortHex).
TEST(JobSpec, HexPrefix) {
  Sha256 h{};
  h[0] = 0xab;
  h[1] = 0x01;
  h[2] = 0xf0;
  EXPECT_EQ(toHex(h).substr(0, 6), "ab01f0");
  EXPECT_EQ(shortHex(h), "ab01f000");
}

}  // namespace
}  // namespace slabfarm::master
