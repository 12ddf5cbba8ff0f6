// runChild: runs an external program to completion and measures it, for benchmarks that time
// another tool (ImageMagick) against our code.
//
// The time is wall clock from just before the spawn to the reaped exit, so it includes the
// exec and the program's start-up, as a user running the tool would see. stdout and stderr go
// to a log file so a failure can be reported with the tool's own words. Blocking; callable
// from one thread at a time (it changes nothing global).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "slabfarm/status.h"

namespace slabfarm::bench {

struct ChildRun {
  int exitCode = -1;        // -1 if it died on a signal
  double seconds = 0;       // wall clock
  double cpuSeconds = 0;    // user + system of the child
  long peakRssKiB = 0;      // the child's maximum resident set
  std::string log;          // its stdout and stderr, at most the last 4 KiB
};

// argv[0] must be an absolute path (no PATH search: the benchmark names the exact binary).
// extraEnv entries are added to (or replace in) this process's environment for the child.
Result<ChildRun> runChild(const std::vector<std::string>& argv,
                          const std::vector<std::pair<std::string, std::string>>& extraEnv,
                          const std::filesystem::path& logPath);

}  // namespace slabfarm::bench
