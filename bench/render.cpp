// bench_render: how much our renderer adds on top of ray casting.
//
// One run renders scene B of docs/benchmarks.md "Reference measurements" (bench/render_scene.h: 2CylinderEngine on a
// ground plane, one point light) at 1920x1080, S = 4, box filter, every standard layer, 8 bits,
// and compares, alternating run by run:
//   (a) Embree alone: the BVH build of the same geometry in the renderer's layout, then exactly
//       the rays the render cast (recorded once, untimed; each render thread records its own
//       rays in order, so a pixel's 16 primary rays stay consecutive), primary rays in 16-wide
//       coherent packets, the other kinds by the fastest Embree call measured in a calibration
//       step (bench/render_embree_cast.h);
//   (b) the whole render: FrameRenderer::create, renderSlab over every slab, assembleFrame and
//       writePsd to a scratch file;
// and reports b/a, which measures everything we add (shading, layers, anti-aliasing, encoding,
// the PSD) over the floor that ray casting sets. Both sides use the same thread count and the
// same Embree device. Goal: median(b) / median(a) <= 1.5. Exit 0 when every run succeeded.
#include <stdlib.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench_report.h"
#include "embree_device.h"
#include "render_embree_cast.h"
#include "render_scene.h"
#include "scratch_dir.h"
#include "slabfarm/frame_assembly.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/psd_reader.h"
#include "slabfarm/psd_writer.h"
#include "slabfarm/render_settings.h"

namespace fs = std::filesystem;
using namespace slabfarm;
using namespace slabfarm::bench;

namespace {

constexpr double kGoalRatio = 1.5;
constexpr int kPrimary = 0;

struct Options {
  int runs = 5;
  uint32_t threads = 2;
  uint32_t recordThreads = 0;  // 0: as --threads
  std::string model = kDefaultBenchModel;
  uint32_t width = 1920, height = 1080;
  int subpixels = 4;
  uint32_t slabRows = 0;
  std::string filter = "box";
  std::string shading = "facet";
  double idleWait = 20;
  bool keepDir = false;
  bool renderOnly = false;
};


using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

double cpuSecondsOfSelf() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + double(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// Busy CPU seconds of the whole machine so far (/proc/stat: user nice system irq softirq steal).
double machineBusySeconds() {
  std::ifstream in("/proc/stat");
  std::string cpu;
  unsigned long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  in >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal;
  return double(user + nice + system + irq + softirq + steal) / double(sysconf(_SC_CLK_TCK));
}

// What other processes used over a stretch of our code, in cores: the machine's busy time
// minus ours, over the wall time. The host is shared; a run with others busy is suspect.
class LoadProbe {
 public:
  LoadProbe() : busy0_(machineBusySeconds()), cpu0_(cpuSecondsOfSelf()), t0_(Clock::now()) {}
  double ownCpu() const { return cpuSecondsOfSelf() - cpu0_; }
  double others() const {
    const double wall = secondsSince(t0_);
    if (wall <= 0) return 0;
    return std::max(0.0, (machineBusySeconds() - busy0_ - ownCpu()) / wall);
  }

 private:
  double busy0_, cpu0_;
  Clock::time_point t0_;
};

// Waits (up to maxSeconds) until other processes use under 0.1 core over half a second, as the
// probe's ray bench did; returns their load in the last half second.
double waitForQuiet(double maxSeconds) {
  const auto start = Clock::now();
  double load = 0;
  do {
    LoadProbe probe;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    load = probe.others();
    if (load < 0.1) break;
  } while (secondsSince(start) < maxSeconds);
  return load;
}

template <class T, class F>
double medianOf(const std::vector<T>& samples, F field) {
  std::vector<double> x;
  for (const T& s : samples) x.push_back(field(s));
  return median(x);
}

int fail(const std::string& message) {
  std::fprintf(stderr, "bench_render: error: %s\n", message.c_str());
  return 1;
}

std::string millions(uint64_t n) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f M", double(n) / 1e6);
  return text;
}

// Side (a): build + every kind cast.
struct EmbreeSample {
  double build = 0;
  std::array<double, kCastKinds> kind{};
  std::array<uint64_t, kCastKinds> hits{};
  double total = 0, cpu = 0, others = 0;
};

// Side (b): the render, by phase.
struct RenderSample {
  double create = 0, slabs = 0, assemble = 0, write = 0, total = 0, cpu = 0, others = 0;
  RenderStatistics stats;
};

std::array<uint64_t, kCastKinds> countsOf(const RaysByKind& rays) {
  std::array<uint64_t, kCastKinds> c{};
  for (size_t k = 0; k < c.size(); ++k) c[k] = rays.index[k].size();
  return c;
}

Result<EmbreeSample> runEmbree(const std::shared_ptr<EmbreeDevice>& device, const Scene& scene, const RaysByKind& rays,
                               const std::array<CastMethod, kCastKinds>& methods, uint32_t threads) {
  EmbreeSample s;
  LoadProbe load;
  const auto start = Clock::now();
  Result<std::unique_ptr<EmbreeRecast>> built = EmbreeRecast::build(device, scene);
  if (!built.ok()) return built.status();
  s.build = secondsSince(start);
  for (size_t k = 0; k < kCastKinds; ++k) {
    if (rays.index[k].empty()) continue;
    const CastResult r = built.value()->cast(rays, rays.index[k], methods[k], threads);
    s.kind[k] = r.seconds;
    s.hits[k] = r.hits;
  }
  s.total = secondsSince(start);
  s.cpu = load.ownCpu();
  s.others = load.others();
  return s;  // the scene is released here, untimed (as the renderer's is on side b)
}

Result<RenderSample> runRender(const Scene& scene, const RenderSettings& settings, const fs::path& output,
                               std::vector<std::string>& layerNames) {
  RenderSample s;
  LoadProbe load;
  const auto start = Clock::now();
  Result<std::unique_ptr<FrameRenderer>> created = FrameRenderer::create(scene, settings);
  if (!created.ok()) return created.status().withContext("FrameRenderer::create");
  FrameRenderer& renderer = *created.value();
  s.create = secondsSince(start);
  if (layerNames.empty())
    for (const RegisteredLayer& l : renderer.layers().layers()) layerNames.push_back(l.description.name);
  auto t = Clock::now();
  std::vector<SlabResult> slabs;
  const uint32_t rows = renderer.slabRows();
  for (uint32_t y0 = 0; y0 < settings.height; y0 += rows) {
    Result<SlabResult> slab = renderer.renderSlab(y0, std::min(settings.height, y0 + rows));
    if (!slab.ok()) return slab.status().withContext("renderSlab " + std::to_string(y0));
    s.stats += slab.value().statistics;
    slabs.push_back(std::move(slab).value());
  }
  s.slabs = secondsSince(t);
  t = Clock::now();
  Result<PsdDocument> doc = assembleFrame(renderer.layers(), settings, std::move(slabs));
  if (!doc.ok()) return doc.status().withContext("assembleFrame");
  s.assemble = secondsSince(t);
  t = Clock::now();
  if (Status w = writePsd(doc.value(), output); !w.isOk()) return w.withContext("writePsd");
  s.write = secondsSince(t);
  s.total = secondsSince(start);
  s.cpu = load.ownCpu();
  s.others = load.others();
  return s;
}

// The untimed recording render: every ray, split by kind, in the order each of `threads` render
// threads cast them. Prints what it recorded.
Result<RaysByKind> recordRays(const Scene& scene, RenderSettings settings, uint32_t threads) {
  const auto start = Clock::now();
  settings.threads = threads;
  Result<std::unique_ptr<FrameRenderer>> created = FrameRenderer::create(scene, settings);
  if (!created.ok()) return created.status().withContext("FrameRenderer::create (recording)");
  FrameRenderer& renderer = *created.value();
  std::vector<RecordedRay> recorded;
  // Room for a primary and a shadow ray per sub-pixel up front: growing a vector of gigabytes
  // copies it over and over (untouched capacity costs no memory).
  recorded.reserve(size_t(settings.width) * settings.height * size_t(settings.subpixels * settings.subpixels) * 2);
  renderer.recordRays(&recorded);
  RenderStatistics stats;
  const uint32_t rows = renderer.slabRows();
  for (uint32_t y0 = 0; y0 < settings.height; y0 += rows) {
    Result<SlabResult> slab = renderer.renderSlab(y0, std::min(settings.height, y0 + rows));
    if (!slab.ok()) return slab.status().withContext("renderSlab " + std::to_string(y0) + " (recording)");
    stats += slab.value().statistics;
  }
  renderer.recordRays(nullptr);
  const double seconds = secondsSince(start);
  const size_t total = recorded.size();
  Result<RaysByKind> split = splitByKind(std::move(recorded));
  if (!split.ok()) return split.status();
  const std::array<uint64_t, kCastKinds> counts = countsOf(split.value());
  std::printf("recording render (untimed, %u thread%s): %.1f s, %s rays (%.1f MB recorded):", threads,
              threads == 1 ? "" : "s", seconds, millions(total).c_str(), double(total * sizeof(RecordedRay)) / 1e6);
  for (int k = 0; k < kCastKinds; ++k)
    std::printf(" %s %s", castKindName(k), millions(counts[static_cast<size_t>(k)]).c_str());
  std::printf("\n");
  if (stats.rays != split.value().rendererKinds)
    std::printf("WARNING: the renderer's counters (RenderStatistics.rays) differ from the recorded rays\n");
  return split;
}

// Output check, untimed: the file parses and is the frame's size with layers in it.
Status checkPsd(const fs::path& path, const RenderSettings& settings, size_t& layerRecords) {
  Result<PsdFile> f = PsdFile::open(path);
  if (!f.ok()) return f.status();
  const PsdInfo& info = f.value().info();
  if (info.width != settings.width || info.height != settings.height)
    return Status::corrupt(path.string() + ": " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                           ", expected " + std::to_string(settings.width) + "x" + std::to_string(settings.height));
  if (info.layers.empty()) return Status::corrupt(path.string() + ": no layers");
  layerRecords = info.layers.size();
  return Status::ok();
}

// The fastest of `candidates` on these rays (best of two casts each), printed as it goes.
CastMethod calibrate(const EmbreeRecast& recast, const RaysByKind& rays, int kind,
                     const std::vector<CastMethod>& candidates, uint32_t threads, bool fixedFirst) {
  const std::vector<uint32_t>& idx = rays.index[static_cast<size_t>(kind)];
  CastMethod best = candidates.front();
  double bestSeconds = 0;
  std::printf("  %-10s", castKindName(kind));
  for (CastMethod m : candidates) {
    double seconds = 0;
    for (int rep = 0; rep < 2; ++rep) {
      const double s = recast.cast(rays, idx, m, threads).seconds;
      seconds = rep == 0 ? s : std::min(seconds, s);
    }
    std::printf("  %s %.1f", castMethodName(m), double(idx.size()) / seconds / 1e6);
    if (bestSeconds == 0 || seconds < bestSeconds) {
      bestSeconds = seconds;
      best = m;
    }
    std::fflush(stdout);
  }
  const CastMethod used = fixedFirst ? candidates.front() : best;
  std::printf("  Mrays/s\n  %-10s  -> %s%s\n", "", castMethodName(used),
              fixedFirst ? (used == best ? " (as the issue asks; also the fastest)" : " (as the issue asks)")
                         : " (fastest)");
  return used;
}

int runBenchmark(const Options& opt) {
  Result<BenchScene> benchScene = makeBenchScene(opt.model, float(opt.width) / float(opt.height));
  if (!benchScene.ok()) return fail(benchScene.status().message());
  const Scene& scene = benchScene.value().scene;

  RenderSettings settings;
  settings.width = opt.width;
  settings.height = opt.height;
  settings.subpixels = opt.subpixels;
  Result<PixelFilter> filter = parsePixelFilter(opt.filter);
  if (!filter.ok()) return fail(filter.status().message());
  settings.filter = filter.value();  // box of one pixel by default: every layer resolved while tracing
  settings.slabRows = opt.slabRows;
  settings.layers = allStandardLayers();
  settings.depth = 8;
  settings.threads = opt.threads;
  if (Status s = applyRenderSetting(settings, "shading", opt.shading); !s.isOk())
    return fail("--shading " + opt.shading + ": " + s.message());
  if (Status s = validateRenderSettings(settings); !s.isOk()) return fail(s.message());
  const uint32_t threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());

  ScratchDir scratch("slabfarm-render-bench", opt.keepDir);
  if (scratch.path().empty()) return fail("cannot create a folder in " + fs::temp_directory_path().string());
  const fs::path output = scratch.path() / "bench_render.psd";

  const uint64_t subpixels = uint64_t(opt.width) * opt.height * uint64_t(opt.subpixels * opt.subpixels);
  std::printf("bench_render: Embree alone (a) vs our full render (b), scene B of docs/benchmarks.md\n");
  std::printf("frame: %ux%u, S = %d (%s sub-pixels), %s filter, %zu standard layers, 8-bit PSD, ray depth %u,"
              " %s shading, %u threads, %d runs each, alternating\n",
              opt.width, opt.height, opt.subpixels, millions(subpixels).c_str(), settings.filter.toString().c_str(),
              settings.layers.size(), settings.rayDepth, opt.shading.c_str(), threads, opt.runs);
  std::printf("scene: %s\n", benchScene.value().description.c_str());
  std::printf("scratch: %s\nload average at start: %s\n", scratch.path().c_str(), loadAverage().c_str());
  std::fflush(stdout);

  // The recording pass, untimed; it creates (and releases) an Embree device of its own thread
  // count. --render-only skips it, the calibration and (a): side (b) alone, for a profiler.
  RaysByKind rays;
  std::array<uint64_t, kCastKinds> counts{};
  std::array<uint64_t, kRenderRayKinds> rendererCounts{};  // what RenderStatistics.rays must say
  if (!opt.renderOnly) {
    Result<RaysByKind> recorded = recordRays(scene, settings, opt.recordThreads ? opt.recordThreads : threads);
    if (!recorded.ok()) return fail(recorded.status().message());
    rays = std::move(recorded).value();
    counts = countsOf(rays);
    rendererCounts = rays.rendererKinds;
  }

  // The options FrameRenderer::create asks for, so the timed renders share this device (held
  // for the whole benchmark, so no run pays for creating it).
  EmbreeDeviceOptions deviceOptions;
  deviceOptions.threads = settings.threads;
  Result<std::shared_ptr<EmbreeDevice>> device = EmbreeDevice::process(deviceOptions);
  if (!device.ok()) return fail(device.status().message());
  std::printf("embree: %s, isa %s, native ray16 %s\n", device.value()->config().c_str(),
              device.value()->isa().c_str(), device.value()->nativePacket16() ? "yes" : "no");

  // Calibration: which Embree call is fastest for each kind (primary: 16-wide packets, fixed).
  std::array<CastMethod, kCastKinds> methods{CastMethod::kIntersect16, CastMethod::kOccluded1,
                                             CastMethod::kIntersect1, CastMethod::kIntersect1,
                                             CastMethod::kIntersect1};
  if (!opt.renderOnly) {
    waitForQuiet(opt.idleWait);
    Result<std::unique_ptr<EmbreeRecast>> recast = EmbreeRecast::build(device.value(), scene);
    if (!recast.ok()) return fail(recast.status().message());
    std::printf("calibration of (a): each call on all rays of its kind, %u threads, best of 2; Mrays/s:\n", threads);
    std::vector<CastMethod> primary = intersectMethods();
    std::iter_swap(primary.begin(), std::find(primary.begin(), primary.end(), CastMethod::kIntersect16));
    for (int k = 0; k < kCastKinds; ++k) {
      if (counts[static_cast<size_t>(k)] == 0) continue;
      const bool shadow = k == 1;
      methods[static_cast<size_t>(k)] =
          calibrate(*recast.value(), rays, k, k == kPrimary ? primary : shadow ? occludedMethods() : intersectMethods(),
                    threads, k == kPrimary);
    }
    std::printf("  embree scene: %zu instances, %s triangles instanced\n", recast.value()->instanceCount(),
                millions(recast.value()->triangleCount()).c_str());
  }

  std::printf("\n%-4s | %-59s | %-52s | %6s\n", "", "(a) Embree alone: build + cast by kind = total",
              "(b) render: create + slabs + assemble + write = total", "");
  std::printf("%-4s | %6s %6s %6s %6s %6s %6s %7s %5s | %6s %6s %6s %6s %7s %5s | %6s\n", "run", "build", "prim",
              "shadow", "refl", "refr", "pass", "total", "oth", "create", "slabs", "asm", "write", "total", "oth", "b/a");
  std::vector<EmbreeSample> aRuns;
  std::vector<RenderSample> bRuns;
  std::vector<std::string> layerNames;
  size_t layerRecords = 0;
  uintmax_t psdBytes = 0;
  for (int run = 1; run <= opt.runs; ++run) {
    if (!opt.renderOnly) {
      waitForQuiet(opt.idleWait);
      Result<EmbreeSample> a = runEmbree(device.value(), scene, rays, methods, threads);
      if (!a.ok()) return fail(a.status().message());
      aRuns.push_back(a.value());
    } else {
      aRuns.push_back(EmbreeSample{});
    }

    std::error_code ec;
    fs::remove(output, ec);
    sync();  // no write-back of the previous file inside this run
    waitForQuiet(opt.idleWait);
    Result<RenderSample> b = runRender(scene, settings, output, layerNames);
    if (!b.ok()) return fail(b.status().message());
    bRuns.push_back(b.value());
    if (opt.renderOnly) rendererCounts = b.value().stats.rays;
    if (b.value().stats.rays != rendererCounts)
      std::printf("WARNING: run %d cast other ray counts than the recording (a render must not depend on threads)\n",
                  run);
    if (Status s = checkPsd(output, settings, layerRecords); !s.isOk()) return fail(s.message());
    psdBytes = fs::file_size(output);

    const EmbreeSample& ea = aRuns.back();
    const RenderSample& rb = bRuns.back();
    std::printf("%-4d | %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f %7.3f %5.2f | %6.3f %6.3f %6.3f %6.3f %7.3f %5.2f | %6.3f\n",
                run, ea.build, ea.kind[0], ea.kind[1], ea.kind[2], ea.kind[3], ea.kind[4], ea.total, ea.others, rb.create, rb.slabs,
                rb.assemble, rb.write, rb.total, rb.others, ea.total > 0 ? rb.total / ea.total : 0.0);
    std::fflush(stdout);
  }

  // Medians.
  EmbreeSample am;
  am.build = medianOf(aRuns, [](const EmbreeSample& s) { return s.build; });
  for (size_t k = 0; k < kCastKinds; ++k)
    am.kind[k] = medianOf(aRuns, [k](const EmbreeSample& s) { return s.kind[k]; });
  am.total = medianOf(aRuns, [](const EmbreeSample& s) { return s.total; });
  am.cpu = medianOf(aRuns, [](const EmbreeSample& s) { return s.cpu; });
  am.others = medianOf(aRuns, [](const EmbreeSample& s) { return s.others; });
  RenderSample bm;
  bm.create = medianOf(bRuns, [](const RenderSample& s) { return s.create; });
  bm.slabs = medianOf(bRuns, [](const RenderSample& s) { return s.slabs; });
  bm.assemble = medianOf(bRuns, [](const RenderSample& s) { return s.assemble; });
  bm.write = medianOf(bRuns, [](const RenderSample& s) { return s.write; });
  bm.total = medianOf(bRuns, [](const RenderSample& s) { return s.total; });
  bm.cpu = medianOf(bRuns, [](const RenderSample& s) { return s.cpu; });
  bm.others = medianOf(bRuns, [](const RenderSample& s) { return s.others; });
  const double trace = medianOf(bRuns, [](const RenderSample& s) { return s.stats.traceSeconds; });
  const double resolve = medianOf(bRuns, [](const RenderSample& s) { return s.stats.resolveSeconds; });
  const double encode = medianOf(bRuns, [](const RenderSample& s) { return s.stats.encodeSeconds; });
  // Per run, then the median: medians of the parts need not add up to the median of the whole.
  const double rest = medianOf(bRuns, [](const RenderSample& s) {
    return s.slabs - s.stats.traceSeconds - s.stats.resolveSeconds - s.stats.encodeSeconds;
  });
  std::vector<double> runRatios;
  for (size_t i = 0; i < bRuns.size(); ++i)
    runRatios.push_back(aRuns[i].total > 0 ? bRuns[i].total / aRuns[i].total : 0);
  std::printf("%-4s | %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f %7.3f %5.2f | %6.3f %6.3f %6.3f %6.3f %7.3f %5.2f | %6.3f\n",
              "med", am.build, am.kind[0], am.kind[1], am.kind[2], am.kind[3], am.kind[4], am.total, am.others, bm.create, bm.slabs,
              bm.assemble, bm.write, bm.total, bm.others, median(runRatios));
  std::printf("(seconds, wall clock; 'oth' = cores other processes used meanwhile; last column: per-run b/a,"
              " median row: median of those)\n");

  if (!opt.renderOnly) {
    const double ratio = bm.total / am.total;
    std::printf("\nratio b/a (median b / median a, wall): %.3f  goal <= %.2f: %s\n", ratio, kGoalRatio,
                ratio <= kGoalRatio ? "met" : "NOT met");
    std::printf("ratio b/a (median b / median a, CPU): %.3f  (a %.2f s, b %.2f s, all threads)\n", bm.cpu / am.cpu,
                am.cpu, bm.cpu);
    std::printf("\nrays per kind (a: median cast time, %u threads):\n", threads);
    for (size_t k = 0; k < kCastKinds; ++k) {
      if (counts[k] == 0) {
        std::printf("  %-10s %10s\n", castKindName(int(k)), "0");
        continue;
      }
      std::printf("  %-10s %10s  %-26s %6.1f Mrays/s  %5.1f%% %s\n", castKindName(int(k)),
                  millions(counts[k]).c_str(), castMethodName(methods[k]), double(counts[k]) / am.kind[k] / 1e6,
                  100.0 * double(aRuns.back().hits[k]) / double(counts[k]), k == 1 ? "occluded" : "hit");
    }
  } else {
    std::printf("\nrays per kind (side b's counters):");
    for (size_t k = 0; k < kRenderRayKinds; ++k)
      std::printf(" %s %s", renderRayKindName(int(k)), millions(rendererCounts[k]).c_str());
    std::printf("\n");
  }

  std::printf("\n(b) by phase (medians; trace/resolve/encode are RenderStatistics summed over slabs):\n");
  auto share = [&](double s) { return 100.0 * s / bm.total; };
  std::printf("  create (scene, BVH, layers) %7.3f s %5.1f%%\n", bm.create, share(bm.create));
  std::printf("  trace + shade sub-pixels    %7.3f s %5.1f%%", trace, share(trace));
  if (!opt.renderOnly) std::printf("   (a's ray casting alone: %.3f s)", am.total - am.build);
  std::printf("\n");
  std::printf("  resolve (anti-aliasing)     %7.3f s %5.1f%%\n", resolve, share(resolve));
  std::printf("  encode PSD rows             %7.3f s %5.1f%%\n", encode, share(encode));
  std::printf("  rest of renderSlab          %7.3f s %5.1f%%\n", rest, share(rest));
  std::printf("  assembleFrame               %7.3f s %5.1f%%\n", bm.assemble, share(bm.assemble));
  std::printf("  writePsd                    %7.3f s %5.1f%%   (%ju B, %zu layer records)\n", bm.write,
              share(bm.write), psdBytes, layerRecords);

  // Anti-aliasing share per layer: thread-seconds, so they add up to more than the wall time
  // of resolve when it runs on several threads.
  std::vector<double> perLayer(layerNames.size(), 0);
  double perLayerTotal = 0;
  for (size_t i = 0; i < perLayer.size(); ++i) {
    perLayer[i] = medianOf(bRuns, [i](const RenderSample& s) {
      return i < s.stats.resolveSecondsPerLayer.size() ? s.stats.resolveSecondsPerLayer[i] : 0.0;
    });
    perLayerTotal += perLayer[i];
  }
  std::printf("\nresolve by layer (median thread-seconds; share of all layers' resolve):\n");
  for (size_t i = 0; i < perLayer.size(); ++i)
    std::printf("  %-20s %7.4f s %5.1f%%\n", layerNames[i].c_str(), perLayer[i],
                perLayerTotal > 0 ? 100.0 * perLayer[i] / perLayerTotal : 0.0);
  std::printf("load average at end: %s\n", loadAverage().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{"bench_render: Embree alone re-casting our render's rays (a) against the full render (b)"};
  app.add_option("--runs", opt.runs, "timed runs of each side (median reported)")->check(CLI::Range(1, 1000));
  app.add_option("--threads", opt.threads, "threads of both sides (0 = one per core)")->check(CLI::Range(0u, 1024u));
  app.add_option("--record-threads", opt.recordThreads,
                 "threads of the untimed recording render (0 = as --threads; 1 = one fixed ray order)")
      ->check(CLI::Range(0u, 1024u));
  app.add_option("--model", opt.model, "the model standing on the ground plane");
  app.add_option("--width", opt.width, "image width in pixels")->check(CLI::Range(16u, 16384u));
  app.add_option("--height", opt.height, "image height in pixels")->check(CLI::Range(16u, 16384u));
  app.add_option("--subpixels", opt.subpixels, "S: S x S sub-pixels per pixel")->check(CLI::Range(1, 8));
  app.add_option("--slab-rows", opt.slabRows, "pixel rows per slab (0 = the renderer's choice)");
  app.add_option("--filter", opt.filter,
                 "pixel filter NAME[:WIDTH] (default box: layers resolved while tracing; wider filters "
                 "store sub-pixels and show the resolve share per layer)");
  app.add_option("--shading", opt.shading, "shading rate: facet (the default) or subpixel (exact, the reference)");
  app.add_option("--idle-wait", opt.idleWait,
                 "seconds to wait before each timed step for other processes to go quiet")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_flag("--keep-dir", opt.keepDir, "keep the scratch folder (the last PSD)");
  app.add_flag("--render-only", opt.renderOnly,
               "time side (b) alone: no recording, no calibration, no (a) (to run under a profiler)");
  CLI11_PARSE(app, argc, argv);
  return runBenchmark(opt);
}
