// The low-resolution cost pre-pass (row_cost_probe.h).
#include "slabfarm/row_cost_probe.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "slabfarm/frame_renderer.h"
#include "slabfarm/scene.h"
#include "slabfarm/slab_result.h"

namespace slabfarm {

namespace {

namespace fs = std::filesystem;

double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

}  // namespace

Result<RowCosts> probeRowCosts(const fs::path& sceneFile, const RenderSettings& settings,
                               const RowCostProbeOptions& options) {
  if (options.scale == 0) return Status::invalidArgument("row cost probe: scale must be at least 1");
  const auto start = std::chrono::steady_clock::now();
  Result<Scene> scene = loadScene(sceneFile);
  if (!scene.ok()) return scene.status();
  RenderSettings probe = settings;
  probe.width = std::max<uint32_t>(1, (settings.width + options.scale - 1) / options.scale);
  probe.height = std::max<uint32_t>(1, (settings.height + options.scale - 1) / options.scale);
  probe.frameLast = probe.frameFirst;
  probe.threads = 1;
  probe.slabRows = 0;
  std::error_code ec;
  fs::create_directories(options.scratch, ec);
  if (ec) return Status::ioError(options.scratch.string() + ": cannot create the probe's folder: " + ec.message());
  struct RemoveScratch {
    const fs::path& dir;
    ~RemoveScratch() {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  } removeScratch{options.scratch};

  Result<std::unique_ptr<FrameRenderer>> made = FrameRenderer::create(scene.value(), probe);
  if (!made.ok()) return made.status().withContext("row cost probe");
  FrameRenderer& renderer = *made.value();
  renderer.setOutputPath((options.scratch / "probe.psd").string());
  RowCosts costs;
  costs.perRow.assign(settings.height, 0.0);
  // Sub-pixel storage grows with the width: the probe's per-row bytes scaled to the frame's.
  costs.storedBytesPerRow = renderer.storedBytesPerRow() * settings.width / probe.width;
  uint64_t carried = 1;  // the composite
  for (const RegisteredLayer& layer : renderer.layers().layers()) carried += slabCarriesLayer(layer) ? 1 : 0;
  costs.resultBytesPerRow = carried * 4 * uint64_t(settings.width) * uint64_t(settings.depth / 8);
  // Thread CPU seconds of rows [y0, y1) of the probe.
  auto timed = [&renderer](uint32_t y0, uint32_t y1) -> Result<double> {
    const double t0 = threadCpuSeconds();
    Result<SlabResult> slab = renderer.renderSlab(y0, y1);
    if (!slab.ok()) return slab.status().withContext("row cost probe");
    return threadCpuSeconds() - t0;
  };
  auto fail = [&renderer](const Status& s) {
    (void)renderer.finishShaders();
    return s;
  };
  // The first call pays for first touches (allocations, caches): not a row's cost.
  if (Result<double> warm = timed(0, 1); !warm.ok()) return fail(warm.status());
  std::vector<double> row(probe.height);
  for (uint32_t r = 0; r < probe.height; ++r) {
    Result<double> t = timed(r, r + 1);
    if (!t.ok()) return fail(t.status());
    row[r] = t.value();
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.maxSeconds > 0 && spent > options.maxSeconds) {
      char why[128];
      std::snprintf(why, sizeof why, "row cost probe: over its %g s after %u of %u rows", options.maxSeconds, r + 1,
                    probe.height);
      return fail(Status::cancelled(why));
    }
  }
  // Every call also costs a fixed amount (the slab's plan, buffers, guard band), which a
  // frame's slab pays once, not per row: measured as the middle quarter of the rows in one call
  // against the same rows one by one, and taken off every row.
  double perCall = 0;
  const uint32_t band = std::max<uint32_t>(2, probe.height / 4);
  if (probe.height >= band && band >= 2) {
    const uint32_t first = (probe.height - band) / 2;
    Result<double> whole = timed(first, first + band);
    if (!whole.ok()) return fail(whole.status());
    double oneByOne = 0;
    for (uint32_t r = first; r < first + band; ++r) oneByOne += row[r];
    perCall = std::clamp((oneByOne - whole.value()) / double(band - 1), 0.0, *std::min_element(row.begin(), row.end()));
  }
  for (uint32_t r = 0; r < probe.height; ++r) {
    // Low-resolution row r stands for the frame's rows [y0, y1), shared out evenly.
    const uint32_t y0 = uint32_t(uint64_t(r) * settings.height / probe.height);
    const uint32_t y1 = uint32_t(uint64_t(r + 1) * settings.height / probe.height);
    for (uint32_t y = y0; y < y1; ++y) costs.perRow[y] = (row[r] - perCall) / double(y1 - y0);
  }
  if (Status st = renderer.finishShaders(); !st.isOk()) return st.withContext("row cost probe");
  costs.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return costs;
}

}  // namespace slabfarm
