// SlabPlanTask (slab_plan_task.h): bundle -> scene files -> row-cost probe -> cut.
#include "slab_plan_task.h"

#include <algorithm>
#include <exception>
#include <fstream>
#include <iterator>
#include <limits>

#include "slabfarm/row_cost_probe.h"
#include "slabfarm/scene_bundle.h"

namespace slabfarm::master {

namespace fs = std::filesystem;

namespace {

// A manifest job's scene as files in `folder`: each blob hard-linked under its name (copied
// where the spool's file system refuses a link); the names were checked when the manifest was.
Result<fs::path> linkSceneFiles(const std::vector<SceneFileBlob>& files, const fs::path& folder) {
  for (const SceneFileBlob& f : files) {
    const fs::path to = folder / f.name;
    std::error_code ec;
    fs::create_directories(to.parent_path(), ec);
    fs::create_hard_link(f.blob, to, ec);
    if (ec && !fs::copy_file(f.blob, to, ec))
      return Status::ioError(f.blob.string() + ": cannot link or copy it as " + f.name + ": " + ec.message());
  }
  return folder / files.front().name;
}

Result<fs::path> sceneOf(const SlabPlanRequest& request) {
  if (!request.sceneFiles.empty()) return linkSceneFiles(request.sceneFiles, request.scratch / "scene");
  std::ifstream in(request.bundleFile, std::ios::binary);
  if (!in) return Status::ioError(request.bundleFile.string() + ": cannot read the scene bundle");
  const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return unpackSceneBundle(bytes, request.bundleHash, request.scratch / "scene");
}

}  // namespace

Result<PlannedSlabs> planSlabsByCost(const SlabPlanRequest& request) {
  Result<fs::path> scene = sceneOf(request);
  if (!scene.ok()) return scene.status();
  RowCostProbeOptions probe;
  probe.scale = request.probeScale;
  probe.maxSeconds = request.probeSeconds;
  probe.scratch = request.scratch / "probe";
  Result<RowCosts> costs = probeRowCosts(scene.value(), request.settings, probe);
  if (!costs.ok()) return costs.status();
  SlabPlanLimits limits = request.limits;
  if (request.maxSlabBytes > 0 && costs.value().storedBytesPerRow > 0)
    limits.maxRows = uint32_t(std::clamp<uint64_t>(request.maxSlabBytes / costs.value().storedBytesPerRow, 1,
                                                   std::numeric_limits<uint32_t>::max()));
  if (request.maxResultBytes > 0 && costs.value().resultBytesPerRow > 0)
    limits.maxRows = std::min(limits.maxRows, uint32_t(std::clamp<uint64_t>(request.maxResultBytes / costs.value().resultBytesPerRow, 1,
                                                                             std::numeric_limits<uint32_t>::max())));
  limits.minRows = std::min(limits.minRows, limits.maxRows);
  Result<std::vector<SlabSpec>> slabs = planSlabs(costs.value().perRow, limits);
  if (!slabs.ok()) return slabs.status();
  return PlannedSlabs{std::move(slabs).value(), costs.value().seconds};
}

std::unique_ptr<SlabPlanTask> SlabPlanTask::start(SlabPlanRequest request) {
  std::unique_ptr<SlabPlanTask> task(new SlabPlanTask());
  task->task_ = ThreadPool::shared().run([state = task->state_, request = std::move(request)] {
    try {
      state->result = planSlabsByCost(request);
    } catch (const std::exception& e) {  // a bad_alloc must not leave the job planning forever
      state->result = Status::ioError(std::string("slab plan: ") + e.what());
    }
    std::error_code ignored;
    fs::remove_all(request.scratch, ignored);
    state->done.store(true, std::memory_order_release);
  });
  return task;
}

SlabPlanTask::~SlabPlanTask() = default;  // task_'s handle waits for the work

bool SlabPlanTask::done() const { return state_->done.load(std::memory_order_acquire); }

Result<PlannedSlabs> SlabPlanTask::take() { return std::move(state_->result); }

}  // namespace slabfarm::master
