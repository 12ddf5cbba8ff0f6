// The master under load (issue 12 item 6; docs/testing.md, "The load test"): 256 simulated
// workers on real sockets and two clients asking status back to back while two jobs' frames
// are assembled and written. Checks correctness only (every job done, frames byte-identical to
// the in-process render, no worker declared dead, every status request answered); the figures
// (status latency, the master's CPU) are printed, and measured in bench/master_load.cpp.
#include <gtest/gtest.h>

#include <cstdio>

#include "load/master_load_run.h"

namespace slabfarm::master::load {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

TEST(MasterLoad, TwoHundredFiftySixWorkersAndStatusClientsWhileFramesAreWritten) {
  LoadScenario s;
  s.dir = fs::path(testing::TempDir()) / "master_load_test";
  fs::remove_all(s.dir);
  s.workers = 256;
  s.statusClients = 2;
  s.jobs = 2;
  // 384 slabs offered at 64 a second (256 workers, 4 s a slab): about 6 s of heartbeats and
  // writes, below what the master's journal takes on a busy machine (~75 results a second, each
  // fsynced on the loop's thread; docs/benchmarks.md "The master under load"), so a worker
  // declared dead means the master went deaf, not that the test offered more than a disk can.
  s.framesPerJob = 12;
  s.renderTime = 4000ms;
  Result<LoadReport> run = runMasterLoad(s);
  ASSERT_TRUE(run.ok()) << run.status().message();
  const LoadReport& r = run.value();
  std::printf("%s\n", describe(s, r).c_str());
  for (const std::string& p : r.problems) ADD_FAILURE() << p;
  EXPECT_EQ(r.jobsDone, 2);
  EXPECT_EQ(r.slabs, 2u * 12 * 16);
  EXPECT_EQ(r.workersDeclaredDead, 0);
  EXPECT_EQ(r.workersAliveAtEnd, 256);
  EXPECT_EQ(r.workers.unanswerable, 0u);
  EXPECT_EQ(r.workers.sendFailures, 0u);
  EXPECT_GT(r.status.count, 0u);
  EXPECT_EQ(r.statusUnanswered, 0u);
  EXPECT_GT(r.workers.masterHeartbeats, 0u);
  fs::remove_all(s.dir);
}

}  // namespace
}  // namespace slabfarm::master::load
