// bench_psd_write: how fast our writePsd writes a big layered document, next to ImageMagick.
//
// One run builds a size x size document of `layers` full-canvas 8-bit RGBA layers of
// rendered-looking content plus their composite (bench_layers.h), then alternates: our
// writer writing it (RLE, default options), ImageMagick's convert writing the same images as
// an RLE PSD, and convert only reading its inputs (the share of its time that is not PSD
// work). Alternating makes load on the two shared cores hit both sides alike; each output is
// checked with identify (untimed) so a broken file is never reported as a speed. MB/s counts
// the raw layer pixels, layers x size^2 x 4 bytes, in MB of 1e6 bytes, for both tools.
// Goal: median(ours) / median(ImageMagick) <= 0.25. Exit 0 when every run succeeded.
#include <stdlib.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench_layers.h"
#include "bench_report.h"
#include "imagemagick_psd.h"
#include "peak_memory.h"
#include "scratch_dir.h"
#include "slabfarm/psd_writer.h"

namespace fs = std::filesystem;
using namespace slabfarm;
using namespace slabfarm::bench;

namespace {

constexpr uint64_t kSeed = 0x51ABFA2Bull;  // fixed: every run of the benchmark sees the same bytes
constexpr double kGoalRatio = 0.25;

struct Options {
  int runs = 3;
  uint32_t size = 4096;
  int layers = 16;
  bool keepDir = false;
};


double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double cpuSecondsOfSelf() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         double(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "bench_psd_write: error: %s\n", message.c_str());
  return 1;
}

// The document: every layer a full-canvas plane per channel, borrowed from `layers`.
PsdDocument makeDocument(const std::vector<RgbaPlanes>& layers, const RgbaPlanes& composite) {
  PsdDocument doc;
  doc.width = doc.height = composite.size;
  doc.depth = 8;
  auto channelsOf = [](const RgbaPlanes& p) {
    RgbaChannels c;
    c.alpha = ChannelData::plane(p.alpha.data());
    c.red = ChannelData::plane(p.red.data());
    c.green = ChannelData::plane(p.green.data());
    c.blue = ChannelData::plane(p.blue.data());
    return c;
  };
  for (size_t i = 0; i < layers.size(); ++i) {
    PsdLayer layer;
    layer.name = "render layer " + std::to_string(i + 1);
    layer.rect = {0, 0, int32_t(composite.size), int32_t(composite.size)};
    layer.channels = channelsOf(layers[i]);
    doc.layers.push_back(std::move(layer));
  }
  doc.composite = channelsOf(composite);
  doc.compositeHasAlpha = true;
  return doc;
}

struct Sample {
  double seconds = 0, cpuSeconds = 0;
};

int runBenchmark(const Options& opt) {
  const uint64_t pixels = uint64_t(opt.size) * opt.size;
  const double megabytes = double(opt.layers) * double(pixels) * 4 / 1e6;
  const size_t images = size_t(opt.layers) + 1;

  // Both sides are resident at once: our planes (4 B/px) and convert's Q16 cache (8 B/px).
  const uint64_t ram = uint64_t(sysconf(_SC_PHYS_PAGES)) * uint64_t(sysconf(_SC_PAGESIZE));
  const uint64_t needed = images * pixels * (4 + 8);
  if (needed > ram / 10 * 8) {
    return fail("needs about " + std::to_string(needed >> 20) + " MiB (our planes + convert's "
                "Q16 cache), more than 80% of this machine's " + std::to_string(ram >> 20) +
                " MiB; lower --size or --layers");
  }

  ScratchDir scratch("slabfarm-psd-bench", opt.keepDir);
  if (scratch.path().empty()) return fail("cannot create a folder in " + fs::temp_directory_path().string());

  std::printf("bench_psd_write: slabfarm writePsd vs ImageMagick %s, RLE PSD\n", "/usr/bin/convert");
  std::printf("document: %d layers + composite, %ux%u, 8-bit RGBA, %d runs each, alternating\n",
              opt.layers, opt.size, opt.size, opt.runs);
  std::printf("MB = raw layer pixel bytes per write = %d x %u^2 x 4 B = %.1f MB (1 MB = 1e6 B)\n",
              opt.layers, opt.size, megabytes);
  std::printf("scratch: %s\nload average at start: %s\n", scratch.path().c_str(), loadAverage().c_str());
  std::fflush(stdout);

  auto t = std::chrono::steady_clock::now();
  const std::vector<RgbaPlanes> layers = renderBenchLayers(opt.size, opt.layers, kSeed);
  const RgbaPlanes composite = compositeOver(layers);
  const double renderSeconds = secondsSince(t);
  t = std::chrono::steady_clock::now();
  Result<ImageMagickPsd> prepared = ImageMagickPsd::prepare(scratch.path(), composite, layers);
  if (!prepared.ok()) return fail(prepared.status().message());
  const ImageMagickPsd& im = prepared.value();
  std::printf("setup (untimed): content %.1f s; convert inputs, %zu rgba files of %.1f MB, %.1f s\n",
              renderSeconds, images, double(im.inputBytes()) / 1e6, secondsSince(t));

  const PsdDocument doc = makeDocument(layers, composite);
  const fs::path ours = scratch.path() / "slabfarm.psd";
  const fs::path theirs = scratch.path() / "imagemagick.psd";
  std::printf("convert, timed: %s\n", im.commandLine(theirs).c_str());
  std::printf("  (its time = exec + start-up, reading %zu raw files from the page cache into its Q16\n"
              "   pixel cache, PSD build + RLE + write to the page cache, exit, no fsync; ours = the whole\n"
              "   writePsd call as shipped, which also fsyncs the file before its rename.\n"
              "   'read only' = the same convert writing null:, the non-PSD share.)\n\n",
              images);

  std::vector<Sample> oursRuns, imRuns, readRuns;
  uint64_t oursPeakExtra = 0;
  long imPeakRssKiB = 0;
  uintmax_t oursBytes = 0, imBytes = 0;
  auto cell = [&](const Sample& s, bool rate) {
    char text[64];
    if (rate) {
      std::snprintf(text, sizeof text, "%7.3f s %7.1f MB/s cpu %6.2f s", s.seconds,
                    megabytes / s.seconds, s.cpuSeconds);
    } else {
      std::snprintf(text, sizeof text, "%7.3f s cpu %6.2f s", s.seconds, s.cpuSeconds);
    }
    return std::string(text);
  };
  auto printRow = [&](const std::string& label, const Sample& a, const Sample& b, const Sample& c) {
    std::printf("%-6s %-34s %-34s %s\n", label.c_str(), cell(a, true).c_str(),
                cell(b, true).c_str(), cell(c, false).c_str());
  };
  std::printf("%-6s %-34s %-34s %s\n", "run", "slabfarm writePsd", "ImageMagick convert",
              "convert read only");
  for (int run = 1; run <= opt.runs; ++run) {
    // Fresh outputs and flushed dirty pages before each timed step, so none pays for the
    // previous one's unlink or write-back.
    std::error_code ec;
    fs::remove(ours, ec);
    fs::remove(theirs, ec);
    sync();

    const uint64_t rssBefore = currentRssBytes();
    resetPeakRss();
    const double cpu0 = cpuSecondsOfSelf();
    t = std::chrono::steady_clock::now();
    const Status written = writePsd(doc, ours);
    Sample mine{secondsSince(t), cpuSecondsOfSelf() - cpu0};
    if (!written.isOk()) return fail("writePsd: " + written.message());
    oursPeakExtra = std::max(oursPeakExtra, peakRssBytes() - std::min(peakRssBytes(), rssBefore));
    if (Status s = im.checkLayeredPsd(ours, opt.layers); !s.isOk()) return fail(s.message());
    oursBytes = fs::file_size(ours);
    oursRuns.push_back(mine);
    sync();

    Result<ChildRun> imRun = im.writePsd(theirs);
    if (!imRun.ok()) return fail(imRun.status().message());
    if (Status s = im.checkLayeredPsd(theirs, opt.layers); !s.isOk()) return fail(s.message());
    imBytes = fs::file_size(theirs);
    imPeakRssKiB = std::max(imPeakRssKiB, imRun.value().peakRssKiB);
    imRuns.push_back({imRun.value().seconds, imRun.value().cpuSeconds});
    sync();

    Result<ChildRun> readRun = im.readOnly();
    if (!readRun.ok()) return fail(readRun.status().message());
    readRuns.push_back({readRun.value().seconds, readRun.value().cpuSeconds});

    printRow(std::to_string(run), mine, imRuns.back(), readRuns.back());
    std::fflush(stdout);
  }

  auto medianOf = [](const std::vector<Sample>& v, double Sample::*field) {
    std::vector<double> x;
    for (const Sample& s : v) x.push_back(s.*field);
    return median(x);
  };
  const double oursMed = medianOf(oursRuns, &Sample::seconds);
  const double imMed = medianOf(imRuns, &Sample::seconds);
  const double readMed = medianOf(readRuns, &Sample::seconds);
  const double oursCpu = medianOf(oursRuns, &Sample::cpuSeconds);
  const double imCpu = medianOf(imRuns, &Sample::cpuSeconds);
  const double readCpu = medianOf(readRuns, &Sample::cpuSeconds);
  const double ratio = oursMed / imMed;

  printRow("median", {oursMed, oursCpu}, {imMed, imCpu}, {readMed, readCpu});
  std::printf("\nratio ours/ImageMagick (median wall): %.3f  goal <= %.2f: %s\n", ratio, kGoalRatio,
              ratio <= kGoalRatio ? "met" : "NOT met");
  std::printf("ratio of median CPU time: %.3f\n", oursCpu / imCpu);
  if (imMed > readMed) {
    std::printf("convert minus its read-only median (its PSD work alone, roughly): %.3f s; ours/that: %.3f\n",
                imMed - readMed, oursMed / (imMed - readMed));
  }
  std::printf("file sizes: slabfarm %ju B (%.1f%% of the raw layers + composite), ImageMagick %ju B\n",
              oursBytes, 100.0 * double(oursBytes) / double(images * pixels * 4), imBytes);
  std::printf("memory: our document holds %.1f MB of planes; writePsd raised this process's peak RSS by"
              " %.1f MB;\n        convert peaked at %.1f MB RSS (Q16 pixel cache: 8 B/px, %.1f MB for %zu images)\n",
              double(images * pixels * 4) / 1e6, double(oursPeakExtra) / 1e6,
              double(imPeakRssKiB) * 1024 / 1e6, double(images * pixels * 8) / 1e6, images);
  std::printf("load average at end: %s\n", loadAverage().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{"bench_psd_write: slabfarm's PSD writer against ImageMagick's convert (RLE)"};
  app.add_option("--runs", opt.runs, "timed runs of each side (median reported)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--size", opt.size, "canvas width and height in pixels")
      ->check(CLI::Range(16u, kPsdMaxSide));
  app.add_option("--layers", opt.layers, "full-canvas layers")->check(CLI::Range(1, 4096));
  app.add_flag("--keep-dir", opt.keepDir, "keep the scratch folder (inputs, outputs, policy)");
  CLI11_PARSE(app, argc, argv);
  return runBenchmark(opt);
}
