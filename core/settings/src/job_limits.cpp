#include "slabfarm/job_limits.h"

#include <limits>
#include <string>

#include "slabfarm/machine_memory.h"

namespace slabfarm {
namespace {

constexpr uint64_t kChannelsPerLayer = 4;    // RGB and transparency: the most a layer has
constexpr uint64_t kSubpixelSampleBytes = 16;  // an RGBA float
constexpr uint32_t kDefaultMaxFrames = 100000;

uint64_t times(uint64_t a, uint64_t b) {
  if (a != 0 && b > std::numeric_limits<uint64_t>::max() / a) return std::numeric_limits<uint64_t>::max();
  return a * b;
}

std::string layersText(const RenderSettings& s) {
  return std::to_string(s.layers.size()) + " layers + composite";
}

}  // namespace

JobLimits defaultJobLimits(uint64_t memoryBytes) {
  JobLimits l;
  l.maxFrameBytes = memoryBytes / 2;
  l.maxSubpixelRowBytes = memoryBytes / 16;
  l.maxFrames = kDefaultMaxFrames;
  return l;
}

uint64_t frameLayerCount(const RenderSettings& s) { return uint64_t(s.layers.size()) + 1; }

uint64_t frameBytes(const RenderSettings& s) {
  const uint64_t pixels = times(s.width, s.height);
  return times(times(pixels, frameLayerCount(s)), kChannelsPerLayer * uint64_t(s.depth / 8));
}

uint64_t subpixelRowBytes(const RenderSettings& s) {
  const uint64_t samples = times(s.width, times(uint64_t(s.subpixels), uint64_t(s.subpixels)));
  return times(times(samples, frameLayerCount(s)), kSubpixelSampleBytes);
}

Status checkJobLimits(const RenderSettings& s, const JobLimits& limits) {
  const std::string size = "size " + std::to_string(s.width) + "x" + std::to_string(s.height);
  if (const uint64_t bytes = frameBytes(s); bytes > limits.maxFrameBytes)
    return Status::invalidArgument(size + ", depth " + std::to_string(s.depth) + ", " + layersText(s) +
                                   ": a frame of " + std::to_string(bytes) + " bytes exceeds max-frame-bytes (" +
                                   byteCountText(limits.maxFrameBytes) + ")");
  if (const uint64_t bytes = subpixelRowBytes(s); bytes > limits.maxSubpixelRowBytes)
    return Status::invalidArgument(size + ", subpixels " + std::to_string(s.subpixels) + ", " + layersText(s) +
                                   ": one row of sub-pixels takes " + std::to_string(bytes) +
                                   " bytes, over max-subpixel-row-bytes (" + byteCountText(limits.maxSubpixelRowBytes) +
                                   ")");
  const uint64_t frames = s.frameLast >= s.frameFirst ? uint64_t(int64_t(s.frameLast) - s.frameFirst) + 1 : 0;
  if (frames > limits.maxFrames)
    return Status::invalidArgument("frames " + std::to_string(s.frameFirst) + "-" + std::to_string(s.frameLast) + ": " +
                                   std::to_string(frames) + " frames exceed max-frames (" +
                                   std::to_string(limits.maxFrames) + ")");
  return Status::ok();
}

}  // namespace slabfarm
