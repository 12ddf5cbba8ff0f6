// SlabRunner: renders the slabs a worker is assigned, with core's FrameRenderer and the
// worker's own shaders only. It keeps one FrameRenderer per job (creating one builds the ray
// scene and loads the shaders: costly), moves it to another frame with setFrame, and gives each
// slab a fresh staging folder `<staging root>/<job>/<frame>/<y0>/` that stands for the output
// folder: shaderFullPSDName is `<staging>/<output file name>`, so the files shaders write beside
// the PSD (idfile's PGMs, glow's temp files) land there, are read back with the slab's rows and
// the folder is removed (docs/worker.md).
//
// Determinism: a slab's rows are exactly what renderFramesInProcess writes for those rows
// (same scene file, same settings; the thread count and the slab split do not change a byte).
//
// Ownership: the runner owns its FrameRenderers; a SlabOutput owns its rows and file bytes.
// Thread contract: one run() (or finishJob) at a time per SlabRunner; shaders() may be read
// from any thread. Cancellation is checked before a job's renderer is created, before the slab
// and after it; core's renderSlab itself is not interruptible, so a cancel waits for the slab
// in progress to end.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <list>
#include <memory>
#include <string>
#include <vector>

#include "shader_inventory.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"
#include "staged_files.h"

namespace slabfarm::worker {

struct SlabTask {
  std::string jobId;                    // one path component: letters, digits, '.', '_', '-'
  std::filesystem::path scenePath;      // the scene file (BundleCache::scenePath)
  RenderSettings settings;              // the job's, parsed (its shader_path and threads are replaced)
  std::vector<ShaderIdentity> requiredShaders;  // the master's expectation; checked when the
                                                // job's renderer is created (empty: no check)
  std::string outputFileName;           // the frame's PSD file name on the master, no folder
  int32_t frame = 0;
  uint32_t y0 = 0, y1 = 0;              // pixel rows [y0, y1)
  std::filesystem::path stagingRoot;
};

struct SlabOutput {
  SlabResult slab;                      // encoded rows of every written layer and the composite
  std::vector<uint32_t> carriedLayers;  // registry indices whose rows slab.layers carries
                                        // (slabCarriesLayer), ascending: what travels
  bool perspective = true;              // the job's camera (the Proc phase's shadePerspectiveFlag)
  std::vector<StagedFile> files;        // what the shaders wrote, relative to the PSD's folder
  std::vector<std::string> warnings;    // set-up warnings, when this run created the job's renderer
};

struct SlabRunnerOptions {
  // The worker's --shader-path folders; SLABFARM_SHADER_PATH and the built-in folder follow
  // (core's search order). A job's own shader_path is the submitter's and is ignored.
  std::vector<std::string> shaderDirectories;
  uint32_t threads = 0;   // render threads; 0 keeps the job's setting
  uint32_t maxJobs = 2;   // renderers kept; the least recently used one beyond is dropped
  StagedFileLimits fileLimits;
};

// The slab's staging folder `<staging root>/<job>/<frame>/<y0>/`, and its removal with the job's
// and frame's folders above it once empty: the runner's own clean-up, and the sandbox's when it
// stops a slab process mid-slab (slab_sandbox.h).
std::filesystem::path slabStagingFolder(const SlabTask& task);
Status removeSlabStaging(const SlabTask& task);

class SlabRunner {
 public:
  // Reads the shader identities of the worker's shader path (errors: an unreadable .so).
  static Result<std::unique_ptr<SlabRunner>> create(SlabRunnerOptions options);
  ~SlabRunner();
  SlabRunner(const SlabRunner&) = delete;
  SlabRunner& operator=(const SlabRunner&) = delete;

  // What this worker's shader path offers (for the hello), as found at create().
  const std::vector<ShaderIdentity>& shaders() const { return shaders_; }

  // Renders one slab. Errors are one line: bad task fields, the scene's load error, a shader
  // the job needs that this worker lacks or has in another version, the renderer's errors,
  // a file the shaders wrote that may not travel (link, special file, caps), kCancelled.
  Result<SlabOutput> run(const SlabTask& task, const std::function<bool()>& cancelled = {});

  // The job is over (done or cancelled): its renderer runs the shaders' Cleanup and is dropped.
  // No error when the runner holds nothing for the job.
  Status finishJob(const std::string& jobId);

  size_t jobsHeld() const { return jobs_.size(); }

 private:
  struct Job;
  explicit SlabRunner(SlabRunnerOptions options, std::vector<ShaderIdentity> shaders);
  Result<Job*> jobFor(const SlabTask& task, const std::function<bool()>& cancelled, std::vector<std::string>& warnings);

  SlabRunnerOptions options_;
  std::vector<ShaderIdentity> shaders_;
  std::list<std::unique_ptr<Job>> jobs_;  // most recently used first
};

}  // namespace slabfarm::worker
