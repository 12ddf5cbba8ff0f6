// Small helpers every benchmark prints with: medians of timed runs and the machine's load
// average (the machine is shared, so each report says how busy it was). Pure functions.
#pragma once

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

namespace slabfarm::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// "1.12 1.21 1.46": /proc/loadavg's 1, 5 and 15 minute averages.
inline std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

}  // namespace slabfarm::bench
