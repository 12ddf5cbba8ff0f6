// FrameTail (frame_tail.h).
#include "frame_tail.h"

#include <algorithm>
#include <cstdio>

namespace slabfarm::master {

namespace {

double secondsBetween(FrameTail::time_point a, FrameTail::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

void FrameTail::assigned(time_point t) {
  if (started_) return;
  started_ = true;
  start_ = t;
}

void FrameTail::slabEnded(time_point t) { ends_.insert(std::upper_bound(ends_.begin(), ends_.end(), t), t); }

double FrameTail::wallSeconds() const { return ends_.empty() ? 0 : secondsBetween(start_, ends_.back()); }

double FrameTail::medianEndSeconds() const {
  return ends_.empty() ? 0 : secondsBetween(start_, ends_[(ends_.size() - 1) / 2]);
}

double FrameTail::tailFraction() const {
  const double wall = wallSeconds();
  return wall > 0 ? (wall - medianEndSeconds()) / wall : 0;
}

std::string FrameTail::line(int32_t frame) const {
  char text[160];
  std::snprintf(text, sizeof text, "frame %d: %zu slabs, wall %.3f s, median slab end %.3f s, tail %.1f %%",
                int(frame), ends_.size(), wallSeconds(), medianEndSeconds(), 100 * tailFraction());
  return text;
}

}  // namespace slabfarm::master
