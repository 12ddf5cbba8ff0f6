// FrameTail: when a frame's slabs ended against when its first slab was handed out — the
// master's per-frame `tail` line (docs/slab-planning.md), which bench/farm reads: the time from
// the median slab's end to the last slab's end, over the frame's wall time (first assignment
// to last accepted result). With an even number of slabs the median is the lower middle one,
// so two slabs give the whole gap between them.
//
// Ownership: plain values. Thread contract: one thread (the master's loop); the caller passes
// the times (its clock), so tests drive it by hand.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace slabfarm::master {

class FrameTail {
 public:
  using time_point = std::chrono::steady_clock::time_point;

  void assigned(time_point t);  // the first call starts the frame's wall time
  void slabEnded(time_point t);  // an accepted result

  double wallSeconds() const;        // first assignment to the last end (0 before any end)
  double medianEndSeconds() const;   // since the first assignment
  double tailFraction() const;       // (last end - median end) / wall; 0 without an end
  // "frame 3: 4 slabs, wall 2.104 s, median slab end 2.050 s, tail 2.6 %"
  std::string line(int32_t frame) const;

 private:
  bool started_ = false;
  time_point start_{};
  std::vector<time_point> ends_;  // sorted
};

}  // namespace slabfarm::master
