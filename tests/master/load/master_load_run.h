// runMasterLoad: the master's load scenario (docs/testing.md, "The load test"; issue 12 item 6).
// A real MasterServer in this process, on loopback, with its journal and frame writer, serves
// `workers` simulated workers (simulated_workers.h: real DEALER sockets that heartbeat every
// second and answer slabs with real results) and `statusClients` clients asking `status` back
// to back (status_poller.h), while it assembles and writes the frames of `jobs` small jobs.
// The report has the figures (status latency, the master's CPU time) and what the test
// checks: every job done, every frame byte-identical to the in-process render, no worker
// declared dead. The test (master_load_test.cpp) runs it short; bench/master_load.cpp longer.
//
// Ownership: the run owns everything it starts and stops it before returning; files go under
// scenario.dir. Thread contract: one run at a time per folder; blocking.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "simulated_workers.h"
#include "slabfarm/status.h"
#include "status_poller.h"

namespace slabfarm::master::load {

struct LoadScenario {
  std::filesystem::path dir;  // scratch: the spool, the farm's and the in-process frames
  int workers = 256;
  int statusClients = 2;
  int jobs = 2;
  int framesPerJob = 8;
  uint32_t width = 48, height = 32, slabRows = 2;  // a small demo frame: 16 slabs
  std::chrono::milliseconds renderTime{500};        // SimulatedWorkerOptions::renderTime
  std::chrono::milliseconds heartbeat{1000};        // the master's and the workers'
  std::chrono::seconds timeout{120};                // the jobs must end by then
};

struct LoadReport {
  double wallSeconds = 0;           // from the first submit to the last job's end
  uint64_t slabs = 0;               // rendered by the farm, every job
  int jobsDone = 0, jobsTotal = 0;
  std::vector<std::string> problems;  // a job not done, a frame unlike the in-process one
  int workersDeclaredDead = 0;      // the master's "is silent: dead" lines
  int workersAliveAtEnd = 0;        // in the master's workers reply
  LatencySummary status;            // round trips, while the jobs ran
  uint64_t statusUnanswered = 0;
  double masterLoopCpuSeconds = 0;  // the master's socket thread, from its start to its stop
  double masterSeconds = 0;         // how long that was
  double processCpuSeconds = 0;     // master + simulated peers, over the jobs (getrusage)
  double peersCpuSeconds = 0;       // the simulated workers' and pollers' threads
  SimulatedWorkerReport workers;
};

// Runs the scenario; an error only when it could not be set up (bind, submit, the reference
// render); what went wrong during the run is in report.problems.
Result<LoadReport> runMasterLoad(const LoadScenario& scenario);

// The report as lines of text, for the test's log and the benchmark's output.
std::string describe(const LoadScenario& scenario, const LoadReport& report);

}  // namespace slabfarm::master::load
