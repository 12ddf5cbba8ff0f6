// MasterServer::Impl: cuts by cost (master_loop.h; docs/slab-planning.md). A submit whose
// slabs follow measured cost gets its probe started on the process's thread pool; the loop
// books the job (scheduler, journal, the client's id) on the first turn after the probe is
// done, so the socket thread never renders. The job's spec already holds equal stand-in slabs:
// a plan that fails is logged and the job goes on with them.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "master_loop.h"
#include "slabfarm/job_settings_wire.h"

namespace slabfarm::master {

namespace fs = std::filesystem;

fs::path MasterServer::Impl::planningFolder() const { return options.spool / "planning"; }

void MasterServer::Impl::startPlanning(const std::string& route, const v1::JobSubmit& s, uint64_t request,
                                       PreparedJob&& p) {
  // The farm the cut is for: the workers alive now (a job submitted to an empty farm gets one
  // slab per frame, which its frames' parallelism still spreads).
  std::vector<FarmWorker> farm;
  for (const WorkerStatus& w : scheduler.workers()) {
    if (!w.alive) continue;
    auto hello = helloOf.find(w.id);
    farm.push_back(FarmWorker{w.threads, hello == helloOf.end() ? 1u : hello->second.max_slabs_in_flight()});
  }
  Result<RenderSettings> settings = jobSubmitSettings(s);  // prepareJob read it already: cannot fail
  if (!settings.ok()) return book(route, s, request, std::move(p), " (not cut by cost: " + settings.status().message() + ")");
  SlabPlanRequest r;
  r.bundleHash = *sha256FromBytes(s.bundle().sha256());  // prepareJob checked it
  r.bundleFile = bundles->path(r.bundleHash);
  r.sceneFiles = p.sceneFiles;  // a manifest job's, as prepareJob checked them
  r.settings = std::move(settings).value();
  r.settings.shaderPath = options.shaderPath;  // the master's own shaders, as its assembler loads them
  r.scratch = planningFolder() / std::to_string(++plansStarted);
  r.probeScale = options.probeScale;
  r.probeSeconds = options.probeSeconds;
  r.limits.targetSlabs = slabsForFarm(farm);
  r.limits.minRows = std::max<uint32_t>(options.minSlabRows, 1);
  r.limits.tailShare = options.slabTailShare;
  r.limits.flatShare = options.slabFlatCostShare;
  r.maxSlabBytes = options.maxSlabBytes;
  r.maxResultBytes = options.maxResultBytes;
  planning.push_back(PlanningJob{route, request, s, std::move(p), SlabPlanTask::start(std::move(r))});
}

void MasterServer::Impl::drainPlans() {
  for (auto it = planning.begin(); it != planning.end();) {
    if (!it->task->done()) {
      ++it;
      continue;
    }
    PlanningJob job = std::move(*it);
    it = planning.erase(it);
    Result<PlannedSlabs> planned = job.task->take();
    std::string how;
    if (planned.ok()) {
      const std::vector<SlabSpec>& slabs = planned.value().slabs;
      for (FrameSpec& f : job.prepared.spec.frames) f.slabs = slabs;
      job.prepared.cutByCost = true;
      char probe[64];
      std::snprintf(probe, sizeof probe, "%.3f", planned.value().probeSeconds);
      how = ", cut by cost (probe " + std::string(probe) + " s)";
      if (slabs.size() > 1 && slabs.size() <= 16) {  // where, for the operator (and bench/farm)
        how += " at rows";
        for (size_t i = 1; i < slabs.size(); ++i) how += (i > 1 ? "," : " ") + std::to_string(slabs[i].y0);
      }
    } else {
      how = ", equal: not cut by cost: " + planned.status().message();
    }
    book(job.route, job.submit, job.request, std::move(job.prepared), how);
  }
}

}  // namespace slabfarm::master
