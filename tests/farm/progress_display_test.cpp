// ProgressDisplay's log lines (not a terminal): one per state change and per written frame,
// the master's messages, and the terminal line's rewrite in place; for a farm job and for an
// in-process render.
#include "progress_display.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace slabfarm::client {
namespace {

std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string text;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  return text;
}

FarmProgress at(JobState state, uint64_t slabs, uint32_t frames, std::string message = {}) {
  FarmProgress p;
  p.status.jobId = "j3";
  p.status.state = state;
  p.status.slabsDone = slabs;
  p.status.slabsTotal = 8;
  p.status.framesDone = frames;
  p.status.framesTotal = 2;
  p.message = std::move(message);
  return p;
}

TEST(ProgressDisplay, LogLinesForStatesFramesAndMessages) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressDisplay display(false, f);
  display.update(at(JobState::kQueued, 0, 0));
  display.update(at(JobState::kRunning, 1, 0));
  display.update(at(JobState::kRunning, 2, 0));  // nothing to say: no line
  display.update(at(JobState::kRunning, 4, 1));
  display.update(at(JobState::kRunning, 4, 1, "worker w2 died, 1 slab re-queued"));
  display.finish();
  const std::string text = contents(f);
  std::fclose(f);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  const std::string expected_start =
      "slabfarm: job j3 queued: slabs 0/8, frames 0/2, 0.00 slabs/s, ETA --:--:--\n"
      "slabfarm: job j3 running: slabs 1/8, frames 0/2, ";
  EXPECT_EQ(text.substr(0, expected_start.size()), expected_start) << text;
  EXPECT_NE(text.find("\nslabfarm: job j3: frame 1/2 written: slabs 4/8, "), std::string::npos) << text;
  EXPECT_NE(text.find("\nslabfarm: job j3: worker w2 died, 1 slab re-queued\n"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4) << text;
}

TEST(ProgressDisplay, ATerminalLineIsRewrittenInPlace) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressDisplay display(true, f);
  display.update(at(JobState::kRunning, 1, 0));
  display.update(at(JobState::kRunning, 2, 0, "frame 0 written"));
  display.finish();
  const std::string text = contents(f);
  std::fclose(f);
  EXPECT_EQ(text.rfind("\r\033[Kjob j3 running: slabs 1/8", 0), 0u) << text;
  EXPECT_NE(text.find("\r\033[Kslabfarm: job j3: frame 0 written\n\r\033[Kjob j3 running: slabs 2/8"),
            std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
}

FrameProgress slab(int32_t frame, uint32_t index, uint32_t done) {
  FrameProgress p;
  p.frame = frame;
  p.frameIndex = index;
  p.frameCount = 2;
  p.slabsDone = done;
  p.slabsTotal = 3;
  p.output = "/out/shot_" + std::to_string(frame) + ".psd";
  return p;
}

TEST(ProgressDisplay, AnInProcessRenderLogsEachFramesEnd) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressDisplay display(false, f);
  for (uint32_t done = 1; done <= 3; ++done) display.update(slab(7, 0, done));
  display.message("frame 7: glow: blurring");
  for (uint32_t done = 1; done <= 3; ++done) display.update(slab(8, 1, done));
  display.finish();
  const std::string text = contents(f);
  std::fclose(f);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  EXPECT_EQ(text.rfind("slabfarm: frame 7: 3 slabs in ", 0), 0u) << text;
  EXPECT_NE(text.find(" s, writing /out/shot_7.psd\nslabfarm: frame 7: glow: blurring\nslabfarm: frame 8: 3 slabs in "),
            std::string::npos) << text;
  EXPECT_NE(text.find(" s, writing /out/shot_8.psd\n"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3) << text;
}

TEST(ProgressDisplay, AnInProcessRendersTerminalLineCountsTheWholeRun) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressDisplay display(true, f);
  display.update(slab(8, 1, 2));
  display.message("warning: late");
  display.finish();
  const std::string text = contents(f);
  std::fclose(f);
  EXPECT_EQ(text.rfind("\r\033[Kframe 8 [2/2]: slabs 2/3, ", 0), 0u) << text;
  EXPECT_NE(text.find(" slabs/s, ETA "), std::string::npos) << text;
  EXPECT_NE(text.find("\r\033[Kslabfarm: warning: late\n"), std::string::npos) << text;
}

TEST(ProgressDisplay, ClockText) {
  EXPECT_EQ(clockText(0), "0:00:00");
  EXPECT_EQ(clockText(3723.4), "1:02:03");
  EXPECT_EQ(clockText(-1), "--:--:--");
  EXPECT_EQ(clockText(1e9), "--:--:--");
}

}  // namespace
}  // namespace slabfarm::client
