// Durations as the worker's log and error lines print them ("3000 ms", "1.25 s").
// Pure functions; thread-safe.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace slabfarm::worker {

inline std::string msText(std::chrono::milliseconds d) { return std::to_string(d.count()) + " ms"; }

inline std::string secondsText(std::chrono::steady_clock::duration d) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f s", std::chrono::duration<double>(d).count());
  return text;
}

}  // namespace slabfarm::worker
