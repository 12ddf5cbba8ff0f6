// Sample sequence: every random number of a render as a pure function of where it is used.
//
// A value is a function of (seed, frame, global sub-pixel x, global sub-pixel y, dimension,
// bounce, index) and of nothing else: not of the slab, the thread or the worker that asks.
// That is what makes every output byte independent of how a frame is split (docs/rendering.md);
// guard rows traced by two slabs get the same numbers. The generator is a counter-based hash
// (splitmix64's 64-bit finaliser, chained), so there is no state to carry or to seed per thread.
//
// Decisions (docs/anti-aliasing.md): primary rays go through the fixed centre of their
// sub-pixel cell by default, because the pixel mask and coverage are defined on a fixed S×S
// grid; stratified jitter inside the cell exists as an option. Shutter time and 2-D samples
// (lens, light, glossy) are stratified over the S×S sub-pixels of a pixel, each dimension
// with its own hashed permutation, so a pixel's sub-pixels together cover [0,1)^k evenly.
//
// Values are plain data; all functions are const and thread-safe.
#pragma once

#include <cstdint>

#include "slabfarm/status.h"

namespace slabfarm {

// Fixed sample dimensions. A caller's own dimension uses kDimFirstFree and up (< 65536).
// Values never change meaning once published: a changed number changes every render.
enum SampleDimension : uint32_t {
  kDimPixelJitter = 0,   // 2-D: position inside the sub-pixel cell (stratified jitter only)
  kDimShutterTime = 1,   // 1-D: shutter time
  kDimLens = 2,          // 2-D: lens position (depth of field)
  kDimLightSelect = 3,   // 1-D: which light when lights are sampled, not summed
  kDimLight = 4,         // 2-D: position on an area light; index = the light
  kDimGlossy = 5,        // 2-D: glossy reflection/refraction direction
  kDimTransmission = 6,  // 1-D: stochastic choice between reflection and refraction
  kDimFirstFree = 16,
};

// How a primary ray sits inside its sub-pixel cell.
enum class SubpixelJitter {
  kCentre,      // the cell centre: fixed grid, exact pixel masks (the default)
  kStratified,  // uniform inside the cell, keyed by kDimPixelJitter
};

struct Sample2 {
  float u = 0;
  float v = 0;
};

// The 64-bit finaliser of splitmix64: a bijection with full avalanche.
constexpr uint64_t mixBits64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The top 24 bits of h as a float in [0, 1): exact, every value a multiple of 2^-24.
constexpr float unitFloatFromBits(uint64_t h) { return float(h >> 40) * 0x1p-24f; }

// A bijection of [0, n) chosen by key (Kensler's hashed permutation with cycle walking).
// REQUIRES: 0 <= i < n, n >= 1.
uint32_t permuteIndex(uint32_t i, uint32_t n, uint32_t key);

// The numbers of one sub-pixel. Cheap to make (one hash); made by SampleSequence::at().
class SubpixelSamples {
 public:
  // A uniform float in [0, 1). REQUIRES: dimension < 65536, bounce < 256.
  float uniform(uint32_t dimension, uint32_t bounce = 0, uint32_t index = 0) const;
  // Two independent uniforms (components 0 and 1 of the same dimension).
  Sample2 uniform2(uint32_t dimension, uint32_t bounce = 0, uint32_t index = 0) const;
  // 1-D value stratified over the S² sub-pixels of this pixel: exactly one sub-pixel per
  // stratum [k/S², (k+1)/S²), the stratum picked by a permutation keyed by the dimension.
  float stratified(uint32_t dimension, uint32_t bounce = 0, uint32_t index = 0) const;
  // 2-D value stratified over the pixel's sub-pixels: exactly one per cell of an S×S grid.
  Sample2 stratified2(uint32_t dimension, uint32_t bounce = 0, uint32_t index = 0) const;

  // The primary ray's film position in frame pixels (x right, y down; pixel p spans [p, p+1)).
  // Centre: ((sx + 0.5) / S, (sy + 0.5) / S).
  Sample2 filmPosition(SubpixelJitter jitter) const;
  // filmPosition(kCentre) of sub-pixel (sx, sy) at S sub-pixels per side, without the hash.
  static Sample2 cellCentre(int32_t sx, int32_t sy, int32_t S) {
    return {float((double(sx) + 0.5) / double(S)), float((double(sy) + 0.5) / double(S))};
  }
  // The shutter time in [open, close] (stratified over the pixel; open when open == close).
  float shutterTime(float open, float close) const;
  Sample2 lens(uint32_t bounce = 0) const { return stratified2(kDimLens, bounce); }
  Sample2 light(uint32_t lightIndex, uint32_t bounce = 0) const {
    return stratified2(kDimLight, bounce, lightIndex);
  }
  Sample2 glossy(uint32_t bounce) const { return stratified2(kDimGlossy, bounce); }

  int32_t x() const { return sx_; }
  int32_t y() const { return sy_; }

 private:
  friend class SampleSequence;
  SubpixelSamples(uint64_t subpixelKey, uint64_t pixelKey, int32_t sx, int32_t sy, int s)
      : key_(subpixelKey), pixelKey_(pixelKey), sx_(sx), sy_(sy), s_(s) {}
  uint32_t stratum(uint32_t dimension, uint32_t bounce, uint32_t index) const;

  uint64_t key_;       // hash of (seed, frame, sx, sy)
  uint64_t pixelKey_;  // hash of (seed, frame, pixel x, pixel y): keys the permutations
  int32_t sx_, sy_;
  int s_;
};

// The sample sequence of one frame of one job.
class SampleSequence {
 public:
  // REQUIRES nothing; rejects subpixels outside 1..8.
  static Result<SampleSequence> create(uint64_t seed, int32_t frame, int subpixels);

  // REQUIRES: sx, sy >= 0 (global sub-pixel coordinates of the frame).
  SubpixelSamples at(int32_t sx, int32_t sy) const;
  int subpixels() const { return s_; }

 private:
  SampleSequence(uint64_t frameKey, int s) : frameKey_(frameKey), s_(s) {}
  uint64_t frameKey_;
  int s_;
};

// The one-call form of SubpixelSamples::uniform (which does not depend on S):
// the same value as SampleSequence::create(seed, frame, S).at(sx, sy).uniform(...).
float sampleUniform(uint64_t seed, int32_t frame, int32_t sx, int32_t sy, uint32_t dimension,
                    uint32_t bounce = 0, uint32_t index = 0);

}  // namespace slabfarm
