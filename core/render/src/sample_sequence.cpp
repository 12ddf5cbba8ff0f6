// Sample sequence: counter-based hashing of (seed, frame, sub-pixel, dimension) to uniforms.
#include "slabfarm/sample_sequence.h"

#include <algorithm>
#include <cassert>
#include <string>

namespace slabfarm {
namespace {

constexpr uint64_t kGolden = 0x9e3779b97f4a7c15ULL;  // odd: multiplying by it is a bijection
// Separates pixel keys from sub-pixel keys: coordinates are < 2^31, so a coordinate word
// xor this salt never equals another coordinate word.
constexpr uint64_t kPixelSalt = 0x8000000080000000ULL;
constexpr uint32_t kPermutationComponent = 3;  // component reserved for stratum permutations
constexpr float kBelowOne = 0x1.fffffep-1f;    // the largest float below 1

uint64_t coordinateWord(int32_t x, int32_t y) {
  return uint64_t(uint32_t(x)) | (uint64_t(uint32_t(y)) << 32);
}

uint64_t frameKeyOf(uint64_t seed, int32_t frame) {
  return mixBits64(mixBits64(seed + kGolden) ^ uint64_t(uint32_t(frame)));
}

// Packs the value's address injectively into 64 bits: dimension 16, bounce 8, component 2,
// index 32 bits.
uint64_t packAddress(uint32_t dimension, uint32_t bounce, uint32_t index, uint32_t component) {
  assert(dimension < 65536 && bounce < 256 && component < 4);
  return uint64_t(dimension & 0xffffu) | (uint64_t(bounce & 0xffu) << 16) |
         (uint64_t(component & 3u) << 24) | (uint64_t(index) << 32);
}

uint64_t valueBits(uint64_t key, uint64_t address) { return mixBits64(key + address * kGolden); }

uint64_t streamBits(uint64_t key, uint32_t dimension, uint32_t bounce, uint32_t index,
                    uint32_t component) {
  return valueBits(key, packAddress(dimension, bounce, index, component));
}

// (k + u) / n as a float strictly below 1 (the sum can round up in float).
float strataValue(uint32_t k, float u, uint32_t n) {
  return std::min(float((double(k) + double(u)) / double(n)), kBelowOne);
}

}  // namespace

uint32_t permuteIndex(uint32_t i, uint32_t n, uint32_t key) {
  assert(n >= 1 && i < n);
  // Every step is invertible on the low k bits (w = 2^k - 1), so the loop is a bijection of
  // [0, 2^k); walking the cycle until the value is below n makes it one of [0, n).
  uint32_t w = n - 1;
  w |= w >> 1;
  w |= w >> 2;
  w |= w >> 4;
  w |= w >> 8;
  w |= w >> 16;
  do {
    i ^= key;
    i *= 0xe170893du;
    i ^= key >> 16;
    i ^= (i & w) >> 4;
    i ^= key >> 8;
    i *= 0x0929eb3fu;
    i ^= key >> 23;
    i ^= (i & w) >> 1;
    i *= 1u | key >> 27;
    i *= 0x6935fa69u;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303u;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3u;
    i ^= (i & w) >> 2;
    i *= 0xc860a3dfu;
    i &= w;
    i ^= i >> 5;
  } while (i >= n);
  return uint32_t((uint64_t(i) + key) % n);
}

float SubpixelSamples::uniform(uint32_t dimension, uint32_t bounce, uint32_t index) const {
  return unitFloatFromBits(streamBits(key_, dimension, bounce, index, 0));
}

Sample2 SubpixelSamples::uniform2(uint32_t dimension, uint32_t bounce, uint32_t index) const {
  return {unitFloatFromBits(streamBits(key_, dimension, bounce, index, 0)),
          unitFloatFromBits(streamBits(key_, dimension, bounce, index, 1))};
}

uint32_t SubpixelSamples::stratum(uint32_t dimension, uint32_t bounce, uint32_t index) const {
  const uint32_t n = uint32_t(s_ * s_);
  const uint32_t local = uint32_t(sx_ % s_) + uint32_t(s_) * uint32_t(sy_ % s_);
  const uint64_t permutationKey =
      streamBits(pixelKey_, dimension, bounce, index, kPermutationComponent);
  return permuteIndex(local, n, uint32_t(permutationKey >> 32));
}

float SubpixelSamples::stratified(uint32_t dimension, uint32_t bounce, uint32_t index) const {
  return strataValue(stratum(dimension, bounce, index), uniform(dimension, bounce, index),
                     uint32_t(s_ * s_));
}

Sample2 SubpixelSamples::stratified2(uint32_t dimension, uint32_t bounce, uint32_t index) const {
  const uint32_t k = stratum(dimension, bounce, index);
  const uint32_t s = uint32_t(s_);
  const Sample2 jitter = uniform2(dimension, bounce, index);
  return {strataValue(k % s, jitter.u, s), strataValue(k / s, jitter.v, s)};
}

Sample2 SubpixelSamples::filmPosition(SubpixelJitter jitter) const {
  if (jitter == SubpixelJitter::kCentre) return cellCentre(sx_, sy_, s_);
  const Sample2 offset = uniform2(kDimPixelJitter);
  return {float((double(sx_) + double(offset.u)) / double(s_)),
          float((double(sy_) + double(offset.v)) / double(s_))};
}

float SubpixelSamples::shutterTime(float open, float close) const {
  if (!(close > open)) return open;
  const float t = stratified(kDimShutterTime);
  return std::min(open + t * (close - open), close);
}

Result<SampleSequence> SampleSequence::create(uint64_t seed, int32_t frame, int subpixels) {
  if (subpixels < 1 || subpixels > 8) {
    return Status::invalidArgument("sample sequence: subpixels " + std::to_string(subpixels) +
                                   " out of range 1..8");
  }
  return SampleSequence(frameKeyOf(seed, frame), subpixels);
}

SubpixelSamples SampleSequence::at(int32_t sx, int32_t sy) const {
  assert(sx >= 0 && sy >= 0);
  const uint64_t subKey = mixBits64(frameKey_ ^ coordinateWord(sx, sy));
  const uint64_t pixelKey = mixBits64(frameKey_ ^ kPixelSalt ^ coordinateWord(sx / s_, sy / s_));
  return SubpixelSamples(subKey, pixelKey, sx, sy, s_);
}

float sampleUniform(uint64_t seed, int32_t frame, int32_t sx, int32_t sy, uint32_t dimension,
                    uint32_t bounce, uint32_t index) {
  const uint64_t subKey = mixBits64(frameKeyOf(seed, frame) ^ coordinateWord(sx, sy));
  return unitFloatFromBits(valueBits(subKey, packAddress(dimension, bounce, index, 0)));
}

}  // namespace slabfarm
