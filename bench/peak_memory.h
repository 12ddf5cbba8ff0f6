// Peak resident memory of this process over a stretch of code (Linux /proc), so the PSD
// benchmark can say how much the writer itself adds on top of the document it is given.
//
// resetPeakRss() restarts the kernel's high-water mark (clear_refs "5", Linux 4.0+);
// peakRssBytes() / currentRssBytes() read VmHWM / VmRSS. 0 when /proc cannot be read.
// Process-wide: measure only while no other thread allocates.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

namespace slabfarm::bench {

inline uint64_t procStatusBytes(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stoull(line.substr(field.size() + 1)) * 1024;
  }
  return 0;
}

inline void resetPeakRss() { std::ofstream("/proc/self/clear_refs") << "5"; }
inline uint64_t peakRssBytes() { return procStatusBytes("VmHWM"); }
inline uint64_t currentRssBytes() { return procStatusBytes("VmRSS"); }

}  // namespace slabfarm::bench
