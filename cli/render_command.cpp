// `slabfarm render [SCENE] [--job JOB.toml] [--demo] -o OUT [settings flags] [-j N]`: renders
// frames of a scene to layered PSDs in this process (--workers 0; docs/render-settings.md), or
// with -j N through a local farm of N worker processes (local_farm.h). Thin: the
// job file and the flag values are render_job.h, the rendering frame_renderer.h. Flags
// override the job file. Exit codes: 0 rendered; 1 the scene or the render failed; 2 the
// command line, its values or the job file are wrong (nothing but the job file was read).
#include <unistd.h>

#include <filesystem>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <algorithm>
#include <vector>

#include "commands.h"
#include "demo_scene_file.h"
#include "progress_display.h"
#include "local_farm.h"
#include "render_setting_flags.h"
#include "slabfarm/demo_scene.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/in_process_render.h"
#include "slabfarm/job_limits.h"
#include "slabfarm/machine_memory.h"
#include "slabfarm/render_job.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/render_settings_doc.h"
#include "slabfarm/scene.h"
#include "stop_signal.h"

namespace slabfarm::cli {
namespace {

int usageError(const std::string& message) {
  std::fprintf(stderr, "slabfarm: error: %s\n", message.c_str());
  return 2;
}

void warn(const std::string& message) {
  std::fprintf(stderr, "slabfarm: warning: %s\n", message.c_str());
}

// `-j N` beyond this is a typo, not a machine.
constexpr int kMaxLocalWorkers = 256;

// One slab of the in-process render as the progress display takes it.
client::FrameProgress frameProgress(const RenderSettings& settings, const std::string& pattern, int32_t frame,
                                    uint32_t done, uint32_t total) {
  client::FrameProgress p;
  p.frame = frame;
  p.frameIndex = uint32_t(frame - settings.frameFirst);
  p.frameCount = uint32_t(settings.frameLast - settings.frameFirst + 1);
  p.slabsDone = done;
  p.slabsTotal = total;
  p.output = frameOutputPath(pattern, frame, p.frameCount > 1);
  return p;
}

struct Options {
  std::string scene;
  std::string job;
  bool demo = false;
  std::string output;
  std::string workers;
  bool settingsTable = false;  // --settings-table: print docs/render-settings.md's table
  RenderSettingFlags settings;  // --size, --subpixels, ...: one per row of the settings table
  std::vector<std::string> shaders;      // --shader, in order
  std::vector<std::string> shaderPath;   // --shader-path, in order
  CLI::Option* workersOption = nullptr;
  CLI::Option* outputOption = nullptr;
};

// -j N / --workers N (or the job's workers = N): N > 0 renders through a local farm.
Status applyWorkerCount(const Options& o, RenderJob& job) {
  const std::string range = "0.." + std::to_string(kMaxLocalWorkers);
  if (o.workersOption->count() == 0) {
    if (job.workers <= kMaxLocalWorkers) return Status::ok();
    return Status::invalidArgument(o.job + ": workers = " + std::to_string(job.workers) + ": must be " + range);
  }
  // A bare -j: one worker process per core (docs/commands.md).
  const std::string workers =
      o.workers.empty() ? std::to_string(std::max(1u, std::thread::hardware_concurrency())) : o.workers;
  const bool number = !workers.empty() && workers.size() <= 4 &&
                      workers.find_first_not_of("0123456789") == std::string::npos;
  if (!number || std::stoi(workers) > kMaxLocalWorkers)
    return Status::invalidArgument("--workers " + workers + ": must be a whole number " + range +
                                   " (a bare -j, last, means one per core)");
  job.workers = std::stoi(workers);
  return Status::ok();
}

// Step 1: the job file, then the flags over it. Errors are usage errors (exit 2).
Result<RenderJob> jobFromOptions(const Options& o) {
  RenderJob job;
  job.settings.layers = defaultLayers();
  if (o.demo && o.job.empty()) {
    // The demo shows off every standard layer, motion blur included, and the bundled
    // post-process shader, glow, unless --layers or --shader choose the layers
    // (docs/demo-scene.md).
    job.settings.layers = allStandardLayers();
    job.settings.shutter = kDemoShutter;
    if (o.shaders.empty() && !o.settings.given("layers"))
      job.settings.shaders.push_back(ShaderSpec{"glow", {}});
  }
  if (!o.job.empty()) {
    Result<RenderJob> loaded = loadRenderJob(o.job);
    if (!loaded.ok()) return loaded.status();
    job = std::move(loaded).value();
  }
  if (Status st = o.settings.applyTo(job.settings); !st.isOk()) return st;
  // Shaders named on the command line come after the job file's, in the order given.
  for (const std::string& text : o.shaders) {
    Result<ShaderSpec> spec = parseShaderSpec(text);
    if (!spec.ok()) return spec.status().withContext("--shader " + text);
    job.settings.shaders.push_back(std::move(spec).value());
  }
  job.settings.shaderPath.insert(job.settings.shaderPath.begin(), o.shaderPath.begin(), o.shaderPath.end());
  if (Status st = applyWorkerCount(o, job); !st.isOk()) return st;
  if (Status st = validateRenderSettings(job.settings); !st.isOk()) return st;
  // The limits a master on this machine applies by default, before the scene is read
  // (docs/limits.md).
  if (Status st = checkJobLimits(job.settings, defaultJobLimits(machineMemoryBytes())); !st.isOk()) return st;
  return job;
}

// Step 2: exactly one scene source — the SCENE argument, --demo (or the job's demo = true), or
// the job's scene — and an output pattern whose folder exists (found now rather than after the
// first frame has rendered). Returns the pattern; errors are usage errors.
Result<std::string> checkSceneAndOutput(const Options& o, const RenderJob& job) {
  std::vector<std::string> sources;
  if (!o.scene.empty()) sources.push_back("the SCENE argument");
  if (o.demo || job.demo) sources.push_back(o.demo ? "--demo" : o.job + "'s demo = true");
  if (!job.scene.empty()) sources.push_back(o.job + "'s scene");
  if (sources.size() != 1) {
    std::string given;
    for (size_t i = 0; i < sources.size(); ++i)
      given += (i == 0 ? "" : i + 1 == sources.size() ? " and " : ", ") + sources[i];
    return Status::invalidArgument("give exactly one of SCENE, --demo or a job file's scene/demo" +
                                   (sources.empty() ? std::string(" (none given)") : " (got " + given + ")"));
  }
  const std::string pattern = o.outputOption->count() > 0 ? o.output : job.output;
  if (pattern.empty()) return Status::invalidArgument("no output: give -o OUT or output in the job file");
  const std::filesystem::path folder =
      std::filesystem::path(frameOutputPath(pattern, job.settings.frameFirst, false)).parent_path();
  std::error_code ec;
  if (!folder.empty() && !std::filesystem::is_directory(folder, ec))
    return Status::invalidArgument(pattern + ": folder " + folder.string() + " does not exist");
  return pattern;
}

std::filesystem::path scenePath(const Options& o, const RenderJob& job) {
  return o.scene.empty() ? job.scene : std::filesystem::path(o.scene);
}

// Step 3 of the in-process path: the scene, with a camera and a light added where it has none.
Result<Scene> loadRenderScene(const Options& o, const RenderJob& job) {
  Scene scene;
  if (o.demo || job.demo) {
    scene = makeDemoScene();
  } else {
    Result<Scene> loaded = loadScene(scenePath(o, job));
    if (!loaded.ok()) return loaded.status();
    scene = std::move(loaded).value();
  }
  for (const std::string& w : scene.warnings) warn(w);
  const AddedDefaults added =
      addDefaultsWhereMissing(scene, float(job.settings.width) / float(job.settings.height));
  if (added.camera) warn("the scene has no camera: rendering through one that frames it");
  if (added.light) warn("the scene has no light: rendering with a key light and ambient");
  return scene;
}

// Step 4: render in this process. Ctrl-C cancels: the frame in progress is not written, a
// shader's Proc phase is told through HostLayersWriteSlabLineProc; a second Ctrl-C kills the
// process.
int renderInThisProcess(const Scene& scene, const RenderJob& job, const std::string& pattern) {
  const StopSignal stop;
  client::ProgressDisplay progress(isatty(STDERR_FILENO) == 1, stderr);
  Result<std::vector<RenderedFrame>> frames = renderFramesInProcess(
      scene, job.settings, pattern,
      [&](int32_t frame, uint32_t done, uint32_t total) {
        progress.update(frameProgress(job.settings, pattern, frame, done, total));
      },
      [&progress](const std::string& line) { progress.message(line); },
      [&stop] { return stop.requested(); });
  progress.finish();
  if (!frames.ok()) return reportError(frames.status());
  for (const RenderedFrame& f : frames.value()) std::printf("%s\n", f.path.c_str());
  std::fprintf(stderr, "slabfarm: %zu frame%s in %.1f s\n", frames.value().size(),
               frames.value().size() == 1 ? "" : "s", progress.elapsedSeconds());
  return 0;
}

int runRender(const Options& o) {
  if (o.settingsTable) {
    std::fputs(renderSettingsMarkdown().c_str(), stdout);
    return 0;
  }
  Result<RenderJob> job = jobFromOptions(o);
  if (!job.ok()) return usageError(job.status().message());
  Result<std::string> pattern = checkSceneAndOutput(o, job.value());
  if (!pattern.ok()) return usageError(pattern.status().message());
  if (job.value().workers > 0) {
    // The farm packs the scene file (a bundle) for its worker processes; the built-in demo
    // travels as a .sfdemo file, from which the workers build the same scene.
    const bool demo = o.demo || job.value().demo;
    const DemoSceneFile demoFile(demo);
    if (!demoFile.status().isOk()) return reportError(demoFile.status());
    return renderWithLocalFarm(job.value(), demo ? demoFile.path() : scenePath(o, job.value()), pattern.value(),
                               job.value().workers);
  }
  Result<Scene> scene = loadRenderScene(o, job.value());
  if (!scene.ok()) return reportError(scene.status());
  return renderInThisProcess(scene.value(), job.value(), pattern.value());
}

}  // namespace

void addRenderCommand(CLI::App& app, CommandRun& run) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "render", "render a scene (a file, --demo or a job file's) to layered PSDs");
  cmd->add_option("scene", o->scene, "scene file (.gltf/.glb or any format Assimp reads)")
      ->type_name("SCENE");
  cmd->add_option("--job", o->job, "TOML job file (docs/render-settings.md); flags override it")
      ->type_name("JOB.toml");
  cmd->add_flag("--demo", o->demo, "render the built-in demo scene");
  o->outputOption = cmd->add_option(
      "-o,--output", o->output,
      "output pattern, e.g. shot_####.psd: the # run becomes the zero-padded frame number")
      ->type_name("OUT");
  o->settings.addTo(*cmd);
  cmd->add_flag("--settings-table", o->settingsTable,
                "print the settings table of docs/render-settings.md (markdown) and exit");
  cmd->add_option("--shader", o->shaders,
                  "apply a layer shader, in order after the standard layers (repeatable); NAME is "
                  "looked up in --shader-path, SLABFARM_SHADER_PATH, then the bundled ones "
                  "(standard, depth, glow, idfile)")
      ->type_name("NAME|PATH[:key=value,...]")
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_option("--shader-path", o->shaderPath, "folder searched for shader NAME.so first (repeatable)")
      ->type_name("DIR")
      ->allow_extra_args(false)
      ->take_all();
  o->workersOption = cmd->add_option(
      "-j,--workers", o->workers,
      "0: render in this process (the default); N: start a master and N worker processes on "
      "loopback and render through them (docs/farm.md); a bare -j: one per core")
      ->type_name("N")
      ->expected(0, 1);
  cmd->footer(
      "Exactly one of SCENE, --demo or the job file's scene/demo. Relative paths in a job file "
      "resolve against its folder.\nExit codes: 0 rendered, 1 the scene or the render failed, "
      "2 bad command line, value or job file.");
  cmd->callback([o, &run] {
    run = [o] { return runRender(*o); };
  });
}

}  // namespace slabfarm::cli
