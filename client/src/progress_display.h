// ProgressDisplay: long work's progress on a stream (stderr), in the two forms of
// docs/commands.md ("Progress"): on a terminal one line rewritten in place; otherwise plain log
// lines — one per event that matters and at most one progress line every 10 s in between. It
// takes the two kinds of progress the CLI shows:
//   - a farm job (`submit --wait`, `render -j`), update(FarmProgress): the line
//     `job j1 running: slabs 12/40, frames 0/1, 3.10 slabs/s, ETA 0:00:11`; log lines when the
//     state changes, when a frame is written, and for the master's messages;
//   - an in-process render (`render`), update(FrameProgress): the line
//     `frame 7 [2/24]: slabs 12/40, 3.10 slabs/s, ETA 0:00:11`; a log line when a frame's slabs
//     are done (`frame 7: 40 slabs in 12.3 s, writing shot_0007.psd`).
// The rate and the ETA are measured here, over the slabs done since the display started. The
// display names no rendering type (plain counters), so the client library keeps none.
//
// Ownership: writes to `out`, which it does not own. Thread contract: one thread at a time.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "farm_status.h"

namespace slabfarm::client {

// "1:02:03"; "--:--:--" for a negative, unknown or absurd time.
std::string clockText(double seconds);

// One slab of an in-process render done.
struct FrameProgress {
  int32_t frame = 0;
  uint32_t frameIndex = 0;  // the frame's place in the run, from 0
  uint32_t frameCount = 1;  // frames in the run
  uint32_t slabsDone = 0, slabsTotal = 0;  // of this frame
  std::string output;       // the frame's PSD, for the line at its end
};

class ProgressDisplay {
 public:
  ProgressDisplay(bool terminal, std::FILE* out);
  void update(const FarmProgress& progress);
  void update(const FrameProgress& progress);
  // One line of its own ("slabfarm: <text>"); on a terminal the progress line is redrawn at
  // the next update.
  void message(const std::string& text);
  // Ends a terminal line so that later messages start on their own line.
  void finish();
  double elapsedSeconds() const;

 private:
  using Clock = std::chrono::steady_clock;
  std::string jobLine(const FarmJobStatus& s, Clock::time_point now) const;
  std::string frameLine(const FrameProgress& p, Clock::time_point now) const;
  std::string paceText(double done, double left, Clock::time_point now) const;
  void show(const std::string& line);  // the terminal's line
  bool logDue(Clock::time_point now) const;

  bool terminal_;
  std::FILE* out_;
  Clock::time_point start_, lastLog_;
  bool lineShown_ = false;
  // A farm job's: the slabs it had done when the display started, what was last shown.
  bool started_ = false;
  uint64_t slabsAtStart_ = 0;
  JobState state_ = JobState::kUnknown;
  uint32_t framesDone_ = 0;
  // An in-process render's: the frame in progress and when its first slab was done.
  int32_t frame_ = INT32_MIN;
  Clock::time_point frameStart_;
};

}  // namespace slabfarm::client
