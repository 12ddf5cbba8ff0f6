// renderSlabTask: what the worker's task thread does with a slab it holds — the fetched bundle
// put into the cache (verified), the scene's path from the cache, SlabRunner::run, and the
// outcome as the message to send: the slab's result in farm's layout (slab_result_wire.h) or a
// failure. A damaged cached copy asks the loop to fetch it again instead of failing the slab.
//
// Ownership: the cache and the runner are borrowed (the daemon owns them and outlives the
// task); the bundle bytes and the rendered rows move into the outcome. Thread contract: runs on
// the task thread, one at a time (SlabRunner's contract); logs nothing itself (the loop prints
// the outcome's lines).
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bundle_cache.h"
#include "slab_assignment.h"
#include "slab_runner.h"
#include "slabfarm/v1/farm.pb.h"
#include "task_thread.h"

namespace slabfarm::worker {

struct SlabRenderInput {
  v1::SlabAssignment assignment;  // for the result's header
  AssignedSlab assigned;          // the task to render, its bundle
  std::string name;               // for the log lines ("job j1 frame 0 slab 3 (rows 48-64)")
  std::vector<uint8_t> bundleBytes;  // fetched now; empty when the cache had the bundle
  std::filesystem::path stagingRoot;
  std::shared_ptr<std::atomic<bool>> cancelled;  // set by the loop; no result once it is
};

TaskOutcome renderSlabTask(BundleCache& cache, SlabRunner& runner, SlabRenderInput input);

}  // namespace slabfarm::worker
