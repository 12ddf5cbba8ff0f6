// SlabPlanTask: one submitted job's cut by cost (docs/slab-planning.md) as a task of the
// process's thread pool — the job's scene bundle unpacked into a scratch folder of the spool,
// the low-resolution row-cost probe (core's row_cost_probe.h) of its first frame, and the cut
// (slab_planner.h) every frame of the job gets. The socket loop starts it on a submit and
// polls done() every turn; it never waits for it, since ThreadPool::Task::wait() would run a
// task no helper has started on the waiting thread: the loop's.
//
// Ownership: the task owns copies of all it reads; its scratch folder is removed when it ends.
// Destroying a SlabPlanTask waits for its work (the master's end: a probe is short).
// Thread contract: start(), done() and take() on one thread (the loop's); the work runs on a
// helper of ThreadPool::shared().
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "job_spec.h"
#include "slab_planner.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/sha256.h"
#include "slabfarm/status.h"
#include "slabfarm/thread_pool.h"

namespace slabfarm::master {

// A manifest job's file (bundle_manifest.h): its name in the scene's folder and the blob in
// the spool that holds its bytes (hashed when it was stored).
struct SceneFileBlob {
  std::string name;
  std::filesystem::path blob;
};

struct SlabPlanRequest {
  // The scene: a manifest job's files (the scene file first), linked from their blobs into the
  // scratch folder; or, when empty, an older client's complete archive in the spool.
  std::vector<SceneFileBlob> sceneFiles;
  std::filesystem::path bundleFile;
  Sha256 bundleHash{};
  RenderSettings settings;           // the job's, with the master's shader path
  std::filesystem::path scratch;     // removed when the task ends
  uint32_t probeScale = 8;           // RowCostProbeOptions::scale
  double probeSeconds = 0;           // RowCostProbeOptions::maxSeconds
  SlabPlanLimits limits;             // targetSlabs and minRows; maxRows from maxSlabBytes
  uint64_t maxSlabBytes = 0;         // a slab's stored sub-pixels at most (0: no bound)
  uint64_t maxResultBytes = 0;       // a slab's result message at most (0: no bound)
};

struct PlannedSlabs {
  std::vector<SlabSpec> slabs;  // the cut of every frame
  double probeSeconds = 0;
};

class SlabPlanTask {
 public:
  static std::unique_ptr<SlabPlanTask> start(SlabPlanRequest request);
  ~SlabPlanTask();
  SlabPlanTask(const SlabPlanTask&) = delete;
  SlabPlanTask& operator=(const SlabPlanTask&) = delete;

  bool done() const;
  // The cut, or why there is none (the bundle, the probe, the planner). REQUIRES done(); once.
  Result<PlannedSlabs> take();

 private:
  struct State {
    std::atomic<bool> done{false};
    Result<PlannedSlabs> result{Status::unsupported("slab plan: not run")};
  };
  SlabPlanTask() = default;
  std::shared_ptr<State> state_ = std::make_shared<State>();
  ThreadPool::Task task_;
};

// The work itself, on the calling thread (the task runs this, then removes request.scratch).
Result<PlannedSlabs> planSlabsByCost(const SlabPlanRequest& request);

}  // namespace slabfarm::master
