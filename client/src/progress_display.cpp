// ProgressDisplay: progress as a terminal line or log lines (progress_display.h).
#include "progress_display.h"

#include <cinttypes>

namespace slabfarm::client {
namespace {

double secondsBetween(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

std::string clockText(double seconds) {
  if (!(seconds >= 0) || seconds > 359999) return "--:--:--";
  const long s = long(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return buf;
}

ProgressDisplay::ProgressDisplay(bool terminal, std::FILE* out)
    : terminal_(terminal), out_(out), start_(Clock::now()), lastLog_(start_), frameStart_(start_) {}

double ProgressDisplay::elapsedSeconds() const { return secondsBetween(start_, Clock::now()); }

// "3.10 slabs/s, ETA 0:00:11": `done` slabs since the display started, `left` to go.
std::string ProgressDisplay::paceText(double done, double left, Clock::time_point now) const {
  const double elapsed = secondsBetween(start_, now);
  const double rate = elapsed > 0 && done > 0 ? done / elapsed : 0;
  const double eta = rate > 0 ? left / rate : -1;
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.2f slabs/s, ETA %s", rate, clockText(eta).c_str());
  return buf;
}

std::string ProgressDisplay::jobLine(const FarmJobStatus& s, Clock::time_point now) const {
  char buf[192];
  std::snprintf(buf, sizeof buf, "job %s %s: slabs %" PRIu64 "/%" PRIu64 ", frames %u/%u, ", s.jobId.c_str(),
                jobStateName(s.state), s.slabsDone, s.slabsTotal, s.framesDone, s.framesTotal);
  return buf + paceText(double(s.slabsDone) - double(slabsAtStart_), double(s.slabsTotal) - double(s.slabsDone), now);
}

std::string ProgressDisplay::frameLine(const FrameProgress& p, Clock::time_point now) const {
  const double done = double(p.frameIndex) * p.slabsTotal + p.slabsDone;
  const double all = double(p.frameCount) * p.slabsTotal;
  char buf[128];
  std::snprintf(buf, sizeof buf, "frame %" PRId32 " [%u/%u]: slabs %u/%u, ", p.frame, p.frameIndex + 1, p.frameCount,
                p.slabsDone, p.slabsTotal);
  return buf + paceText(done, all - done, now);
}

void ProgressDisplay::show(const std::string& line) {
  std::fprintf(out_, "\r\033[K%s", line.c_str());
  std::fflush(out_);
  lineShown_ = true;
}

bool ProgressDisplay::logDue(Clock::time_point now) const { return secondsBetween(lastLog_, now) >= 10; }

void ProgressDisplay::message(const std::string& text) {
  if (lineShown_) std::fputs("\r\033[K", out_);
  std::fprintf(out_, "slabfarm: %s\n", text.c_str());
  lineShown_ = false;
}

void ProgressDisplay::update(const FarmProgress& progress) {
  const FarmJobStatus& s = progress.status;
  const Clock::time_point now = Clock::now();
  if (!started_) {
    started_ = true;
    slabsAtStart_ = s.slabsDone;
  }
  // What happened goes on its own line in both modes; a terminal then redraws its bar.
  if (!progress.message.empty()) message("job " + s.jobId + ": " + progress.message);
  if (terminal_) {
    show(jobLine(s, now));
  } else if (s.state != state_) {
    message(jobLine(s, now));
    lastLog_ = now;
  } else if (s.framesDone != framesDone_) {
    const std::string counters = jobLine(s, now);
    message("job " + s.jobId + ": frame " + std::to_string(s.framesDone) + "/" + std::to_string(s.framesTotal) +
            " written: " + counters.substr(counters.find("slabs ")));
    lastLog_ = now;
  } else if (logDue(now)) {
    message(jobLine(s, now));
    lastLog_ = now;
  }
  state_ = s.state;
  framesDone_ = s.framesDone;
}

void ProgressDisplay::update(const FrameProgress& p) {
  const Clock::time_point now = Clock::now();
  if (p.frame != frame_) {
    frame_ = p.frame;
    frameStart_ = now;
  }
  if (terminal_) {
    show(frameLine(p, now));
  } else if (p.slabsTotal > 0 && p.slabsDone == p.slabsTotal) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "frame %" PRId32 ": %u slab%s in %.1f s, writing ", p.frame, p.slabsTotal,
                  p.slabsTotal == 1 ? "" : "s", secondsBetween(frameStart_, now));
    message(buf + p.output);
    lastLog_ = now;
  } else if (logDue(now)) {
    message(frameLine(p, now));
    lastLog_ = now;
  }
}

void ProgressDisplay::finish() {
  if (lineShown_) std::fputc('\n', out_);
  lineShown_ = false;
}

}  // namespace slabfarm::client
