// renderSlabTask: what the worker's task thread does with a slab it holds — the fetched bundle
// put into the cache (verified), or the fetched blobs into the blob cache (each verified) and
// the scene's folder pinned for the render, the cache trimmed to its bound; the scene's path, SlabRunner::run, and the
// outcome as the message to send: the slab's result in farm's layout (slab_result_wire.h) or a
// failure. A damaged cached copy asks the loop to fetch it again instead of failing the slab.
//
// Ownership: the cache and the runner are borrowed (the daemon owns them and outlives the
// task); the bundle bytes and the rendered rows move into the outcome. Thread contract: runs on
// the task thread, one at a time (SlabRunner's contract); logs nothing itself (the loop prints
// the outcome's lines).
// With a sandbox, the render itself happens in the slab process (docs/sandbox.md).
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "blob_cache.h"
#include "bundle_cache.h"
#include "scene_fetch.h"
#include "slab_assignment.h"
#include "slab_runner.h"
#include "slab_sandbox.h"
#include "slabfarm/v1/farm.pb.h"
#include "task_thread.h"

namespace slabfarm::worker {

struct SlabRenderInput {
  v1::SlabAssignment assignment;  // for the result's header
  AssignedSlab assigned;          // the task to render, its bundle
  std::string name;               // for the log lines ("job j1 frame 0 slab 3 (rows 48-64)")
  std::vector<uint8_t> bundleBytes;  // fetched now; empty when the cache had the bundle
  // A manifest bundle (AssignedSlab::manifest set): its manifest, and the blobs fetched now.
  std::optional<BundleManifest> manifest;
  std::vector<FetchedBlob> blobs;
  std::shared_ptr<FetchLock> fetchLock;  // released once the blobs are in the cache (shared:
                                         // the task is a copyable std::function)
  std::filesystem::path stagingRoot;
  std::shared_ptr<std::atomic<bool>> cancelled;  // set by the loop; no result once it is
};

// The caches are the archive cache (older masters' bundles) and the blob cache (manifests).
// With a sandbox the slab renders in the slab process (slab_sandbox.h), else by `runner` here.
TaskOutcome renderSlabTask(BundleCache& cache, BlobCache& blobs, SlabRunner& runner, SlabSandbox* sandbox,
                           SlabRenderInput input);

// The task rendered by `runner` and the message to send (the result, or a failure; none when
// cancelled), with the log lines: the render step of renderSlabTask in this process, and what
// the slab process does with each slab it is sent (slab_process.h).
TaskOutcome renderTaskOutcome(SlabRunner& runner, const v1::SlabAssignment& assignment, const SlabTask& task,
                              const std::string& name, const std::function<bool()>& cancelled);

}  // namespace slabfarm::worker
