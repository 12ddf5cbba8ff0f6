// ProgressDisplay: a farm job's progress on a stream (stderr), the way `slabfarm render` shows
// its own (docs/render-settings.md "Progress"): on a terminal one line rewritten in place
// (`job j1 running: slabs 12/40, frames 0/1, 3.10 slabs/s, ETA 0:00:11`); otherwise plain log
// lines — when the state changes, when a frame is written, the master's progress messages, and
// at most one line every 10 s in between. The rate and the ETA are measured here, over the
// slabs done since the display started.
// Ownership: writes to `out`, which it does not own. Thread contract: one thread at a time.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "farm_status.h"

namespace slabfarm::client {

// "1:02:03"; "--:--:--" for a negative, unknown or absurd time.
std::string clockText(double seconds);

class ProgressDisplay {
 public:
  ProgressDisplay(bool terminal, std::FILE* out);
  void update(const FarmProgress& progress);
  // One line of its own ("slabfarm: <text>"); on a terminal the progress line is redrawn at
  // the next update.
  void message(const std::string& text);
  // Ends a terminal line so that later messages start on their own line.
  void finish();
  double elapsedSeconds() const;

 private:
  using Clock = std::chrono::steady_clock;
  std::string line(const FarmJobStatus& s, Clock::time_point now) const;

  bool terminal_;
  std::FILE* out_;
  Clock::time_point start_, lastLog_;
  bool started_ = false;
  uint64_t slabsAtStart_ = 0;
  JobState state_ = JobState::kUnknown;
  uint32_t framesDone_ = 0;
  bool lineShown_ = false;
};

}  // namespace slabfarm::client
