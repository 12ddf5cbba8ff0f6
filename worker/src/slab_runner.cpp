// Rendering assigned slabs with core (slab_runner.h).
#include "slab_runner.h"

#include <algorithm>

#include "worker_limits.h"
#include "slabfarm/machine_memory.h"
#include "slabfarm/relative_name.h"
#include "slabfarm/scene.h"

namespace slabfarm::worker {

namespace fs = std::filesystem;

struct SlabRunner::Job {
  std::string id;
  std::string fingerprint;  // scene path + settings as rendered: a change means a new renderer
  std::unique_ptr<FrameRenderer> renderer;
};

namespace {

// Job ids name a staging folder: one plain component.
Status checkJobId(const std::string& id) {
  if (id.empty() || id.size() > 128 || id == "." || id == ".." ||
      id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") != std::string::npos)
    return Status::invalidArgument("job id " + quotedName(id) +
                                   ": must be 1..128 letters, digits, '.', '_' or '-' (and not '.' or '..')");
  return Status::ok();
}

Status checkOutputFileName(const std::string& name) {
  if (Status s = checkRelativeName(name); !s.isOk()) return s.withContext("output file name");
  if (name.find('/') != std::string::npos)
    return Status::invalidArgument("output file name " + quotedName(name) + ": a file name, without folders");
  return Status::ok();
}

// The job's settings as this worker renders them: its own shader folders and thread count, and
// shaders named by file looked up by name (a worker never loads a path the job names).
RenderSettings workerSettings(RenderSettings s, const SlabRunnerOptions& o) {
  s.shaderPath = o.shaderDirectories;
  if (o.threads != 0) s.threads = o.threads;
  for (ShaderSpec& spec : s.shaders)
    if (shaderSpecIsPath(spec.nameOrPath)) spec.nameOrPath = fs::path(spec.nameOrPath).stem().string();
  return s;
}

std::string fingerprintOf(const fs::path& scene, const RenderSettings& s) {
  std::string f = scene.string() + '\n';
  for (const std::string& name : renderSettingNames()) f += name + '=' + renderSettingText(s, name) + '\n';
  for (const ShaderSpec& spec : s.shaders) {
    f += "shader=" + spec.nameOrPath;
    for (const auto& [k, v] : spec.params) f += ',' + k + '=' + v;
    f += '\n';
  }
  for (const std::string& d : s.shaderPath) f += "shader_path=" + d + '\n';
  return f;
}

// Removes the slab's staging folder and the job's and frame's folders above it once empty.
Status removeStaging(const fs::path& staging, const fs::path& root) {
  std::error_code ec;
  fs::remove_all(staging, ec);
  if (ec) return Status::ioError(staging.string() + ": cannot remove the staging folder: " + ec.message());
  for (fs::path p = staging.parent_path(); p != root && p.string().size() > root.string().size(); p = p.parent_path()) {
    std::error_code ignored;
    if (!fs::remove(p, ignored)) break;  // not empty: another slab of the job or frame is staged
  }
  return Status::ok();
}

}  // namespace

fs::path slabStagingFolder(const SlabTask& task) {
  return task.stagingRoot.lexically_normal() / task.jobId / std::to_string(task.frame) / std::to_string(task.y0);
}

Status removeSlabStaging(const SlabTask& task) { return removeStaging(slabStagingFolder(task), task.stagingRoot.lexically_normal()); }

SlabRunner::SlabRunner(SlabRunnerOptions options, std::vector<ShaderIdentity> shaders)
    : options_(std::move(options)), shaders_(std::move(shaders)) {}

SlabRunner::~SlabRunner() {
  for (auto& job : jobs_) (void)job->renderer->finishShaders();
}

Result<std::unique_ptr<SlabRunner>> SlabRunner::create(SlabRunnerOptions options) {
  ShaderSearchPath path;
  path.directories = options.shaderDirectories;
  Result<std::vector<ShaderIdentity>> shaders = shaderIdentities(path);
  if (!shaders.ok()) return shaders.status();
  if (options.maxJobs == 0) options.maxJobs = 1;
  return std::unique_ptr<SlabRunner>(new SlabRunner(std::move(options), std::move(shaders).value()));
}

Status SlabRunner::finishJob(const std::string& jobId) {
  auto it = std::find_if(jobs_.begin(), jobs_.end(), [&](const auto& j) { return j->id == jobId; });
  if (it == jobs_.end()) return Status::ok();
  const Status s = (*it)->renderer->finishShaders();
  jobs_.erase(it);
  return s.withContext("job " + jobId);
}

Result<SlabRunner::Job*> SlabRunner::jobFor(const SlabTask& task, const std::function<bool()>& cancelled,
                                            std::vector<std::string>& warnings) {
  const RenderSettings settings = workerSettings(task.settings, options_);
  const std::string fingerprint = fingerprintOf(task.scenePath, settings);
  auto it = std::find_if(jobs_.begin(), jobs_.end(), [&](const auto& j) { return j->id == task.jobId; });
  if (it != jobs_.end()) {
    if ((*it)->fingerprint == fingerprint) {
      jobs_.splice(jobs_.begin(), jobs_, it);
      return jobs_.front().get();
    }
    (void)finishJob(task.jobId);  // the same id with another scene or settings: start again
  }
  if (cancelled && cancelled()) return Status::cancelled("cancelled before the renderer was set up");
  if (Status s = checkShaders(task.requiredShaders, shaders_); !s.isOk()) return s;
  Result<Scene> scene = loadScene(task.scenePath);
  if (!scene.ok()) return scene.status();
  Result<std::unique_ptr<FrameRenderer>> renderer = FrameRenderer::create(scene.value(), settings);
  if (!renderer.ok()) return renderer.status();
  warnings = scene.value().warnings;
  for (const std::string& w : renderer.value()->warnings()) warnings.push_back(w);
  auto job = std::make_unique<Job>();
  job->id = task.jobId;
  job->fingerprint = fingerprint;
  job->renderer = std::move(renderer).value();
  jobs_.push_front(std::move(job));
  while (jobs_.size() > options_.maxJobs) {
    (void)jobs_.back()->renderer->finishShaders();
    jobs_.pop_back();
  }
  return jobs_.front().get();
}

Result<SlabOutput> SlabRunner::run(const SlabTask& task, const std::function<bool()>& cancelled) {
  const std::string where = "job " + task.jobId + ", frame " + std::to_string(task.frame) + ", rows " +
                            std::to_string(task.y0) + ".." + std::to_string(task.y1);
  auto fail = [&](const Status& s) { return s.withContext(where); };
  if (Status s = checkJobId(task.jobId); !s.isOk()) return s;
  if (Status s = checkOutputFileName(task.outputFileName); !s.isOk()) return fail(s);
  if (!(task.y0 < task.y1 && task.y1 <= task.settings.height))
    return fail(Status::invalidArgument("rows must satisfy y0 < y1 <= height " + std::to_string(task.settings.height)));
  static const uint64_t kMemory = machineMemoryBytes();
  if (Status s = checkSlabLimits(task.settings, task.y1 - task.y0, kMemory); !s.isOk()) return fail(s);
  if (task.stagingRoot.empty()) return fail(Status::invalidArgument("no staging folder root"));
  if (cancelled && cancelled()) return fail(Status::cancelled("cancelled before the slab"));

  SlabOutput out;
  Result<Job*> job = jobFor(task, cancelled, out.warnings);
  if (!job.ok()) return fail(job.status());
  FrameRenderer& renderer = *job.value()->renderer;
  if (renderer.frame() != task.frame) {
    if (Status s = renderer.setFrame(task.frame); !s.isOk()) {
      (void)finishJob(task.jobId);
      return fail(s);
    }
  }

  const fs::path root = task.stagingRoot.lexically_normal();
  const fs::path staging = slabStagingFolder(task);
  std::error_code ec;
  fs::remove_all(staging, ec);  // a leftover of a crash: the slab starts from nothing
  fs::create_directories(staging, ec);
  if (ec) return fail(Status::ioError(staging.string() + ": cannot create the staging folder: " + ec.message()));
  renderer.setOutputPath((staging / task.outputFileName).string());

  Result<SlabResult> slab = cancelled && cancelled() ? Result<SlabResult>(Status::cancelled("cancelled before the slab"))
                                                     : renderer.renderSlab(task.y0, task.y1);
  Result<std::vector<StagedFile>> files = slab.ok() ? collectStagedFiles(staging, task.outputFileName, options_.fileLimits)
                                                    : Result<std::vector<StagedFile>>(std::vector<StagedFile>{});
  if (Status s = removeStaging(staging, root); !s.isOk()) out.warnings.push_back(s.message());
  if (!slab.ok()) {
    // A failed shader call may leave a shader mid-frame: the next slab gets a new renderer.
    if (slab.status().code() != StatusCode::kCancelled) (void)finishJob(task.jobId);
    return fail(slab.status());
  }
  if (!files.ok()) return fail(files.status());
  if (cancelled && cancelled()) return fail(Status::cancelled("cancelled while the slab rendered"));
  out.slab = std::move(slab).value();
  out.files = std::move(files).value();
  out.perspective = job.value()->renderer->perspective();
  const std::vector<RegisteredLayer>& layers = renderer.layers().layers();
  for (size_t i = 0; i < layers.size() && i < out.slab.layers.size(); ++i)
    if (slabCarriesLayer(layers[i])) out.carriedLayers.push_back(uint32_t(i));
  return out;
}

}  // namespace slabfarm::worker
