// SimulatedWorkers: many workers in one process for the master's load test and benchmark
// (docs/testing.md, "The load test"). Each is a real ZeroMQ DEALER connected to the master, as
// a worker daemon's socket is: it says hello (one slab in flight), heartbeats every
// `heartbeat`, asks for one slab at a time and answers each assignment after a simulated render
// time with the slab's real result from a SlabReplay, then asks again. One thread polls all
// of them.
//
// Ownership: owns its ZeroMQ context, the sockets and the thread; borrows the replay, which
// must outlive it. Thread contract: construct and stop() on one thread; the sockets live on
// the simulation's thread only.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "slab_replay.h"

namespace slabfarm::master::load {

struct SimulatedWorkerOptions {
  int count = 256;
  std::chrono::milliseconds heartbeat{1000};
  // How long a slab "renders" before its result is sent: this value x 0.75..1.25 (seeded), so
  // results arrive spread out as from real workers rather than in lockstep.
  std::chrono::milliseconds renderTime{500};
  uint32_t seed = 1;
};

struct SimulatedWorkerReport {
  uint64_t assignments = 0;       // received
  uint64_t results = 0;           // sent
  uint64_t unanswerable = 0;      // assignments naming rows the replay has not
  uint64_t cancels = 0;           // received
  uint64_t masterHeartbeats = 0;  // received
  uint64_t sendFailures = 0;
  // The longest any worker went without a message from the master, from its hello on (a real
  // worker reconnects after 3 s of it), and how many workers went more than 3 s.
  std::chrono::milliseconds longestMasterSilence{0};
  int workersSilencedPast3s = 0;
  double threadCpuSeconds = 0;  // the simulation thread's CPU time
};

class SimulatedWorkers {
 public:
  // Connects `options.count` workers to `endpoint` and starts them.
  SimulatedWorkers(const std::string& endpoint, const SlabReplay& replay, SimulatedWorkerOptions options);
  ~SimulatedWorkers();
  SimulatedWorkers(const SimulatedWorkers&) = delete;
  SimulatedWorkers& operator=(const SimulatedWorkers&) = delete;

  // Stops the workers (they vanish without a word, like killed ones) and reports.
  SimulatedWorkerReport stop();

 private:
  struct Simulation;
  std::unique_ptr<Simulation> simulation_;
  std::atomic<bool> stop_{false};
  SimulatedWorkerReport report_;
  std::thread thread_;
};

}  // namespace slabfarm::master::load
