// bench_master_load: the master's load test, longer and with flags (docs/benchmarks.md, "The
// master under load"): N simulated workers and clients asking status back to back while the
// master assembles small frames; prints status latency (p50/p99/max), the master's CPU time,
// and the correctness checks of the test (tests/master/master_load_test.cpp).
//
//   build/bin/bench_master_load --workers 256 --seconds 60
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "load/master_load_run.h"
#include "scratch_dir.h"

int main(int argc, char** argv) {
  using namespace slabfarm::master::load;
  CLI::App app{"The master under load: simulated workers, status clients, small frames"};
  LoadScenario s;
  int seconds = 30;
  int renderMs = 1500;  // 170 results a second from 256 workers: more than the journal takes
  app.add_option("--workers", s.workers, "simulated workers")->check(CLI::Range(1, 4096));
  app.add_option("--seconds", seconds, "the run's length if the master keeps up (sets the frame count)")
      ->check(CLI::Range(1, 3600));
  app.add_option("--render-ms", renderMs, "a simulated slab's render time")->check(CLI::Range(1, 60000));
  app.add_option("--jobs", s.jobs, "jobs submitted at once")->check(CLI::Range(1, 64));
  app.add_option("--status-clients", s.statusClients, "clients asking status back to back")->check(CLI::Range(0, 64));
  app.add_option("--slab-rows", s.slabRows, "rows per slab of the 48x32 frames")->check(CLI::Range(1, 32));
  CLI11_PARSE(app, argc, argv);
  s.renderTime = std::chrono::milliseconds(renderMs);
  // Slabs the workers get through in `seconds`, spread over the jobs' frames.
  const double slabsPerFrame = std::ceil(double(s.height) / s.slabRows);
  const double slabs = double(seconds) * s.workers * 1000.0 / renderMs;
  s.framesPerJob = std::max(1, int(std::ceil(slabs / (slabsPerFrame * s.jobs))));
  s.timeout = std::chrono::seconds(10 * seconds + 120);
  slabfarm::bench::ScratchDir scratch("slabfarm-master-load-bench", false);
  if (scratch.path().empty()) {
    std::fprintf(stderr, "bench_master_load: cannot make a temporary folder\n");
    return 1;
  }
  s.dir = scratch.path();
  slabfarm::Result<LoadReport> r = runMasterLoad(s);
  if (!r.ok()) {
    std::fprintf(stderr, "bench_master_load: %s\n", r.status().message().c_str());
    return 1;
  }
  std::printf("%s\n", describe(s, r.value()).c_str());
  // The test's checks: a worker declared dead fails the run as a wrong frame does.
  const LoadReport& report = r.value();
  return report.problems.empty() && report.workersDeclaredDead == 0 && report.workersAliveAtEnd == s.workers ? 0 : 1;
}
