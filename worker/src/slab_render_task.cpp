// renderSlabTask (slab_render_task.h).
#include "slab_render_task.h"

#include <chrono>
#include <optional>
#include <utility>

#include "duration_text.h"
#include "slabfarm/slab_result_wire.h"
#include "slabfarm/text.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The runner's output as farm's result layout carries it (the staged files become the
// result's shader files, by name beside the PSD).
SlabDelivery deliveryOf(SlabOutput&& output) {
  SlabDelivery d;
  d.frame = output.slab.frame;
  d.result = std::move(output.slab);
  d.perspective = output.perspective;
  for (StagedFile& f : output.files) d.files.push_back({std::move(f.relativeName), std::move(f.bytes)});
  return d;
}

// The scene of the slab's bundle, put into the cache first when it was just fetched.
// nullopt with `out` filled when there is nothing to render.
std::optional<fs::path> sceneOf(BundleCache& cache, const SlabRenderInput& in, TaskOutcome& out) {
  if (!in.bundleBytes.empty()) {
    if (Status s = cache.put(in.assigned.bundle, in.bundleBytes); !s.isOk()) {
      out.message = encodeSlabFailure(in.assignment, s.message(), false);
      return std::nullopt;
    }
  }
  Result<fs::path> scene = cache.scenePath(in.assigned.bundle);
  if (scene.ok()) return scene.value();
  // A damaged cached copy was removed: fetch it again rather than fail the slab.
  if (scene.status().code() == StatusCode::kCorrupt && in.bundleBytes.empty()) out.refetch = true;
  else out.message = encodeSlabFailure(in.assignment, scene.status().message(), false);
  out.log.push_back(in.name + ": " + scene.status().message());
  return std::nullopt;
}

// A manifest bundle: the fetched blobs put into the blob cache, the scene's folder pinned for
// the render, then the cache trimmed (never what the pin holds). nullopt with `out` filled
// when there is nothing to render.
std::optional<ScenePin> pinnedSceneOf(BlobCache& blobs, SlabRenderInput& in, TaskOutcome& out) {
  for (const FetchedBlob& b : in.blobs) {
    if (Status s = blobs.put(b.hash, b.bytes); !s.isOk()) {
      out.message = encodeSlabFailure(in.assignment, s.message(), false);
      out.log.push_back(in.name + ": " + s.message());
      return std::nullopt;
    }
  }
  in.blobs.clear();
  in.fetchLock.reset();  // they are in the cache: workers waiting for them look again
  Result<ScenePin> pin = blobs.acquire(*in.assigned.manifest, *in.manifest);
  if (!pin.ok()) {
    // Missing (evicted by another worker sharing the cache) or damaged (removed): fetched again.
    out.refetch = true;
    out.log.push_back(in.name + ": " + pin.status().message());
    return std::nullopt;
  }
  if (Status s = blobs.trim(); !s.isOk()) out.log.push_back(in.name + ": blob cache: " + s.message());
  return std::move(pin).value();
}

}  // namespace

TaskOutcome renderTaskOutcome(SlabRunner& runner, const v1::SlabAssignment& assignment, const SlabTask& task,
                              const std::string& name, const std::function<bool()>& cancelled) {
  TaskOutcome out;
  out.slab = true;
  try {
    const Clock::time_point t0 = Clock::now();
    Result<SlabOutput> output = runner.run(task, cancelled);
    if (!output.ok()) {
      if (output.status().code() != StatusCode::kCancelled)
        out.message = encodeSlabFailure(assignment, output.status().message(), false);
      out.log.push_back(name + ": " + firstLine(output.status().message()));
      return out;
    }
    for (const std::string& w : output.value().warnings) out.log.push_back(name + ": warning: " + firstLine(w));
    out.log.push_back(name + ": rendered in " + secondsText(Clock::now() - t0));
    const std::vector<uint32_t> carried = std::move(output.value().carriedLayers);
    out.message = encodeSlabResult(assignment, deliveryOf(std::move(output).value()), carried);
  } catch (const std::exception& e) {
    // Core does not throw; memory can still run out (a slab too large).
    out.message = encodeSlabFailure(assignment, std::string("worker: ") + e.what(), false);
    out.log.push_back(name + ": " + e.what());
  }
  return out;
}

TaskOutcome renderSlabTask(BundleCache& cache, BlobCache& blobs, SlabRunner& runner, SlabSandbox* sandbox,
                           SlabRenderInput in) {
  TaskOutcome out;
  out.slab = true;
  try {
    std::optional<ScenePin> pin;  // held until the render ends
    std::optional<fs::path> scene;
    if (in.assigned.manifest) {
      pin = pinnedSceneOf(blobs, in, out);
      if (pin) scene = pin->scenePath();
    } else {
      scene = sceneOf(cache, in, out);
    }
    if (!scene) return out;
    SlabTask task = in.assigned.task;
    task.scenePath = *scene;
    task.stagingRoot = in.stagingRoot;
    TaskOutcome rendered = sandbox != nullptr ? sandbox->render(in.assignment, task, in.name, *in.cancelled)
                                              : renderTaskOutcome(runner, in.assignment, task, in.name,
                                                                  [cancelled = in.cancelled] { return cancelled->load(); });
    for (std::string& line : rendered.log) out.log.push_back(std::move(line));
    out.message = std::move(rendered.message);
  } catch (const std::exception& e) {
    // Core does not throw; memory can still run out (a bundle or a slab too large).
    out.message = encodeSlabFailure(in.assignment, std::string("worker: ") + e.what(), false);
    out.log.push_back(in.name + ": " + e.what());
  }
  return out;
}

}  // namespace slabfarm::worker
