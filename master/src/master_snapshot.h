// MasterSnapshot: the master's state as the HTTP side shows it (docs/api.md), taken by the loop
// at most every MasterOptions::snapshotEvery and published through the SnapshotBoard
// (snapshot_board.h). It is immutable once published, so the HTTP threads serialise it while
// the loop goes on: they never touch the loop's state (docs/master-threads.md).
// Jobs are shared pointers so that an ended job's message (frames and slabs included) is built
// once and shared by every later snapshot.
// Thread contract: const after publication; read from any thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "master_metrics.h"
#include "slabfarm/v1/farm.pb.h"
#include "wire_traffic.h"

namespace slabfarm::master {

struct MasterSnapshot {
  std::string version;     // slabfarm/version.h
  std::string gitCommit;   // its build's commit ("unknown" outside git)
  double uptimeSeconds = 0;
  std::string endpoint;    // the ZeroMQ endpoint, port resolved
  bool keyed = false;      // CURVE keys in force (docs/keys.md)
  uint64_t masterRun = 0;  // JobStatus.master_run
  // Every job, this run's and the journal's ended ones, in id order, with frames and slabs.
  std::vector<std::shared_ptr<const v1::JobStatus>> jobs;
  std::vector<v1::WorkerStatus> workers;  // every worker seen, in id order, slabs in flight included
  uint64_t queueDepth = 0;                // slabs waiting for a worker, over every job
  MasterMetrics metrics;
  WireCounters wire;
};

}  // namespace slabfarm::master
