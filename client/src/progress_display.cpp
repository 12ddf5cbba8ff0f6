// ProgressDisplay: a farm job's progress as a terminal line or log lines (progress_display.h).
#include "progress_display.h"

#include <cinttypes>

namespace slabfarm::client {

std::string clockText(double seconds) {
  if (!(seconds >= 0) || seconds > 359999) return "--:--:--";
  const long s = long(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return buf;
}

ProgressDisplay::ProgressDisplay(bool terminal, std::FILE* out)
    : terminal_(terminal), out_(out), start_(Clock::now()), lastLog_(start_) {}

double ProgressDisplay::elapsedSeconds() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

std::string ProgressDisplay::line(const FarmJobStatus& s, Clock::time_point now) const {
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double done = double(s.slabsDone) - double(slabsAtStart_);
  const double rate = elapsed > 0 && done > 0 ? done / elapsed : 0;
  const double left = double(s.slabsTotal) - double(s.slabsDone);
  const double eta = rate > 0 ? left / rate : -1;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "job %s %s: slabs %" PRIu64 "/%" PRIu64 ", frames %u/%u, %.2f slabs/s, ETA %s",
                s.jobId.c_str(), jobStateName(s.state), s.slabsDone, s.slabsTotal, s.framesDone,
                s.framesTotal, rate, clockText(eta).c_str());
  return buf;
}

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
  if (!terminal_) {
    if (s.state != state_) {
      message(line(s, now));
      lastLog_ = now;
    } else if (s.framesDone != framesDone_) {
      const std::string counters = line(s, now);
      message("job " + s.jobId + ": frame " + std::to_string(s.framesDone) + "/" +
            std::to_string(s.framesTotal) + " written: " + counters.substr(counters.find("slabs ")));
      lastLog_ = now;
    } else if (std::chrono::duration<double>(now - lastLog_).count() >= 10) {
      message(line(s, now));
      lastLog_ = now;
    }
  } else {
    std::fprintf(out_, "\r\033[K%s", line(s, now).c_str());
    std::fflush(out_);
    lineShown_ = true;
  }
  state_ = s.state;
  framesDone_ = s.framesDone;
}

void ProgressDisplay::finish() {
  if (lineShown_) std::fputc('\n', out_);
  lineShown_ = false;
}

}  // namespace slabfarm::client
