// JobLimits (slabfarm/job_limits.h) and the machine's memory and byte counts they derive from
// (slabfarm/machine_memory.h): each limit's boundary — at the limit accepted, one over refused —
// the error line naming the setting and the limit, and sizes that would overflow.
#include "slabfarm/job_limits.h"

#include <gtest/gtest.h>

#include <limits>

#include "slabfarm/machine_memory.h"

namespace slabfarm {
namespace {

RenderSettings settingsOf(uint32_t width, uint32_t height, int subpixels, int depth) {
  RenderSettings s;
  s.width = width;
  s.height = height;
  s.subpixels = subpixels;
  s.depth = depth;
  return s;
}

JobLimits unlimited() {
  JobLimits l;
  l.maxFrameBytes = l.maxSubpixelRowBytes = std::numeric_limits<uint64_t>::max();
  l.maxFrames = std::numeric_limits<uint32_t>::max();
  return l;
}

TEST(JobLimitsTest, SizesFollowTheirFormulas) {
  RenderSettings s = settingsOf(640, 360, 4, 16);
  s.layers = allStandardLayers();
  const uint64_t layers = s.layers.size() + 1;
  EXPECT_EQ(frameLayerCount(s), layers);
  EXPECT_EQ(frameBytes(s), 640ull * 360 * layers * 4 * 2);
  EXPECT_EQ(subpixelRowBytes(s), 640ull * 4 * 4 * layers * 16);
}

TEST(JobLimitsTest, TheFrameLimitAcceptsItsOwnSizeAndRefusesOneByteMore) {
  const RenderSettings s = settingsOf(1920, 1080, 2, 8);
  JobLimits l = unlimited();
  l.maxFrameBytes = frameBytes(s);
  EXPECT_TRUE(checkJobLimits(s, l).isOk());
  l.maxFrameBytes = frameBytes(s) - 1;
  const Status st = checkJobLimits(s, l);
  ASSERT_FALSE(st.isOk());
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("size 1920x1080"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("exceeds max-frame-bytes (" + byteCountText(l.maxFrameBytes) + ")"), std::string::npos)
      << st.message();
  EXPECT_EQ(st.message().find('\n'), std::string::npos);
}

TEST(JobLimitsTest, OnePixelRowMoreOverTheFrameLimitIsRefused) {
  RenderSettings s = settingsOf(1000, 1000, 1, 8);
  JobLimits l = unlimited();
  l.maxFrameBytes = frameBytes(s);
  s.height = 1001;
  EXPECT_FALSE(checkJobLimits(s, l).isOk());
}

TEST(JobLimitsTest, TheSubpixelRowLimitAtItsBoundary) {
  const RenderSettings s = settingsOf(3840, 2160, 8, 32);
  JobLimits l = unlimited();
  l.maxSubpixelRowBytes = subpixelRowBytes(s);
  EXPECT_TRUE(checkJobLimits(s, l).isOk());
  l.maxSubpixelRowBytes -= 1;
  const Status st = checkJobLimits(s, l);
  ASSERT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("subpixels 8"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("max-subpixel-row-bytes"), std::string::npos) << st.message();
}

TEST(JobLimitsTest, TheFrameCountLimitAtItsBoundary) {
  RenderSettings s = settingsOf(16, 16, 1, 8);
  JobLimits l = unlimited();
  l.maxFrames = 100;
  s.frameFirst = 5;
  s.frameLast = 104;  // 100 frames
  EXPECT_TRUE(checkJobLimits(s, l).isOk());
  s.frameLast = 105;
  const Status st = checkJobLimits(s, l);
  ASSERT_FALSE(st.isOk());
  EXPECT_EQ(st.message(), "frames 5-105: 101 frames exceed max-frames (100)");
  s.frameFirst = 0;
  s.frameLast = std::numeric_limits<int32_t>::max();  // what the settings table allows
  EXPECT_FALSE(checkJobLimits(s, defaultJobLimits(uint64_t(64) << 30)).isOk());
}

TEST(JobLimitsTest, AnAbsurdJobIsRefusedOnAnyMachineAndNothingWraps) {
  RenderSettings s = settingsOf(kMaxImageSide, kMaxImageSide, kMaxSubpixels, 32);
  s.layers = allStandardLayers();
  EXPECT_GT(frameBytes(s), uint64_t(1) << 44);  // 300000^2 x 17 x 4 x 4: about 24 TB
  const Status st = checkJobLimits(s, defaultJobLimits(uint64_t(1) << 40));  // even with 1 TiB
  ASSERT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("size 300000x300000"), std::string::npos) << st.message();
  // 10^6 layers (duplicates are not refused by the table) still saturate, never wrap.
  s.layers.assign(1000000, LayerContent::kDiffuse);
  EXPECT_GT(frameBytes(s), uint64_t(1) << 60);
}

TEST(JobLimitsTest, DefaultsAreFractionsOfTheMemory) {
  const JobLimits l = defaultJobLimits(uint64_t(16) << 30);
  EXPECT_EQ(l.maxFrameBytes, uint64_t(8) << 30);
  EXPECT_EQ(l.maxSubpixelRowBytes, uint64_t(1) << 30);
  EXPECT_EQ(l.maxFrames, 100000u);
  // The default render (and a 4K 32-bit frame of every layer) fits a 16 GiB machine.
  EXPECT_TRUE(checkJobLimits(RenderSettings{}, l).isOk());
  RenderSettings uhd = settingsOf(3840, 2160, 8, 32);
  uhd.layers = allStandardLayers();
  EXPECT_TRUE(checkJobLimits(uhd, l).isOk());
}

TEST(MachineMemoryTest, MemTotalIsReadInKibibytes) {
  EXPECT_EQ(memTotalBytes("MemFree: 12 kB\nMemTotal:       24683768 kB\nSwap: 0 kB\n").value(), 24683768ull * 1024);
  EXPECT_FALSE(memTotalBytes("MemFree: 12 kB\n").ok());
  EXPECT_FALSE(memTotalBytes("MemTotal: lots kB\n").ok());
  EXPECT_FALSE(memTotalBytes("MemTotal: 99999999999999999999999 kB\n").ok());
  EXPECT_GT(machineMemoryBytes(), uint64_t(64) << 20);
}

TEST(MachineMemoryTest, ByteCountsParseWithBinaryUnits) {
  EXPECT_EQ(parseByteCount("1000000").value(), 1000000u);
  EXPECT_EQ(parseByteCount("512M").value(), uint64_t(512) << 20);
  EXPECT_EQ(parseByteCount("512MiB").value(), uint64_t(512) << 20);
  EXPECT_EQ(parseByteCount("6G").value(), uint64_t(6) << 30);
  EXPECT_EQ(parseByteCount("2TiB").value(), uint64_t(2) << 40);
  EXPECT_EQ(parseByteCount("4K").value(), 4096u);
  for (const char* bad : {"", "G", "12Q", "12 G", "12Gb", "-1", "17179869184T", "99999999999999999999"})
    EXPECT_FALSE(parseByteCount(bad).ok()) << bad;
  EXPECT_EQ(byteCountText(uint64_t(6) << 30), "6 GiB");
  EXPECT_EQ(byteCountText(uint64_t(1536) << 20), "1536 MiB");
  EXPECT_EQ(byteCountText(1000001), "1000001 bytes, 976.6 KiB");
  EXPECT_EQ(byteCountText(12341884416), "12341884416 bytes, 11.5 GiB");
  EXPECT_EQ(byteCountText(1000), "1000 bytes");
  EXPECT_EQ(byteCountText(uint64_t(12341884) << 10), "12638089216 bytes, 11.8 GiB");
  EXPECT_EQ(byteCountText(0), "0 bytes");
}

}  // namespace
}  // namespace slabfarm
