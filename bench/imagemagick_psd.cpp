// ImageMagickPsd: inputs, resource policy, timed convert and identify check (see the header).
#include "imagemagick_psd.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace slabfarm::bench {
namespace {

constexpr const char* kConvert = "/usr/bin/convert";
constexpr const char* kIdentify = "/usr/bin/identify";

// Writes planes as the interleaved R,G,B,A bytes convert's `rgba:` reader takes.
Status writeRgbaFile(const RgbaPlanes& image, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  const size_t size = image.size;
  std::vector<uint8_t> row(size * 4);
  for (size_t y = 0; y < size && out; ++y) {
    for (size_t x = 0; x < size; ++x) {
      const size_t i = y * size + x;
      row[4 * x + 0] = image.red[i];
      row[4 * x + 1] = image.green[i];
      row[4 * x + 2] = image.blue[i];
      row[4 * x + 3] = image.alpha[i];
    }
    out.write(reinterpret_cast<const char*>(row.data()), std::streamsize(row.size()));
  }
  out.close();
  if (!out) return Status::ioError(path.string() + ": cannot write");
  return Status::ok();
}

// Why a policy file, and why this way (ImageMagick 6.9.11-60 Q16 as Debian 12 ships it):
// /etc/ImageMagick-6/policy.xml caps memory 256MiB, map 512MiB, disk 1GiB, area 128MP and
// width/height 16KP. A Q16 pixel cache takes 8 bytes a pixel (four 16-bit samples), so the
// default job, 17 images of 4096x4096, needs 17 x 128MiB = 2.1GiB of cache: more than the
// 1.75GiB of all three tiers together. convert then fails on the 9th image with "cache
// resources exhausted", prints nothing, exits 1 and leaves a valid-looking PSD of the first
// 8 images behind (hence checkLayeredPsd). What raises the limits, as tested on this build:
//  * `-limit memory 4GiB` and MAGICK_MEMORY_LIMIT etc.: no. SetMagickResourceLimit clamps
//    every request to the policy value (`identify -limit memory 4GiB -list resource` still
//    shows 256MiB); these can only lower a limit.
//  * MAGICK_CONFIGURE_PATH=<dir with policy.xml>: yes. 6.9.11 searches that path before
//    /etc/ImageMagick-6, loads every policy.xml it finds, and the first matching resource
//    entry wins, so `identify -list resource` shows the values below. Nothing under /etc is
//    touched and the override reaches only the convert processes this benchmark starts.
//    (Later releases may stop honouring this; the frame-count check would then catch it.)
// The limits are sized from the job: the whole cache in memory when it fits in 3/4 of RAM
// (the benchmark times PSD writing, not disk spill), map as much again, and disk spill room
// in the benchmark's own folder (MAGICK_TMPDIR) beyond that.
Status writePolicy(const std::filesystem::path& path, uint32_t size, size_t images) {
  const uint64_t pixels = uint64_t(size) * size;
  const uint64_t cacheBytes = pixels * 8 * images;
  const uint64_t ram = uint64_t(sysconf(_SC_PHYS_PAGES)) * uint64_t(sysconf(_SC_PAGESIZE));
  const uint64_t memory = std::min<uint64_t>(cacheBytes + cacheBytes / 4 + (uint64_t(256) << 20), ram / 4 * 3);
  const uint64_t side = std::max<uint64_t>(size, 16384);
  std::ofstream out(path, std::ios::trunc);
  out << "<policymap>\n"
      << "  <!-- Written by bench_psd_write: room for " << images << " images of " << size
      << "x" << size << " in a Q16 pixel cache (see bench/imagemagick_psd.cpp). -->\n"
      << "  <policy domain=\"resource\" name=\"memory\" value=\"" << memory << "B\"/>\n"
      << "  <policy domain=\"resource\" name=\"map\" value=\"" << memory << "B\"/>\n"
      << "  <policy domain=\"resource\" name=\"disk\" value=\"" << 2 * cacheBytes << "B\"/>\n"
      << "  <policy domain=\"resource\" name=\"area\" value=\"" << pixels << "P\"/>\n"
      << "  <policy domain=\"resource\" name=\"width\" value=\"" << side << "P\"/>\n"
      << "  <policy domain=\"resource\" name=\"height\" value=\"" << side << "P\"/>\n"
      << "</policymap>\n";
  out.close();
  if (!out) return Status::ioError(path.string() + ": cannot write");
  return Status::ok();
}

std::string describeFailure(const std::string& what, const ChildRun& run) {
  std::string log = run.log;
  while (!log.empty() && (log.back() == '\n' || log.back() == ' ')) log.pop_back();
  if (log.empty()) log = "no message (6.9.11 says nothing when its pixel cache runs out)";
  return what + " exited " + std::to_string(run.exitCode) + ": " + log;
}

}  // namespace

Result<ImageMagickPsd> ImageMagickPsd::prepare(const std::filesystem::path& dir,
                                               const RgbaPlanes& composite,
                                               const std::vector<RgbaPlanes>& layers) {
  ImageMagickPsd im;
  im.dir_ = dir;
  im.size_ = composite.size;
  std::vector<const RgbaPlanes*> images{&composite};
  for (const RgbaPlanes& layer : layers) images.push_back(&layer);
  for (size_t i = 0; i < images.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, i == 0 ? "im-composite.rgba" : "im-layer%03zu.rgba", i);
    im.inputs_.push_back(dir / name);
    if (Status s = writeRgbaFile(*images[i], im.inputs_.back()); !s.isOk()) return s;
    im.inputBytes_ += uint64_t(im.size_) * im.size_ * 4;
  }
  if (Status s = writePolicy(dir / "policy.xml", im.size_, images.size()); !s.isOk()) return s;
  return im;
}

std::vector<std::string> ImageMagickPsd::convertArgs(const std::string& output) const {
  const std::string geometry = std::to_string(size_) + "x" + std::to_string(size_);
  // -size/-depth describe the raw inputs; -depth 8 also makes the PSD 8-bit. -compress RLE
  // applies to the merged image and to every layer's channels.
  std::vector<std::string> args{kConvert, "-size", geometry, "-depth", "8"};
  for (const auto& input : inputs_) args.push_back("rgba:" + input.string());
  args.insert(args.end(), {"-compress", "RLE", output});
  return args;
}

std::vector<std::pair<std::string, std::string>> ImageMagickPsd::environment() const {
  return {{"MAGICK_CONFIGURE_PATH", dir_.string()}, {"MAGICK_TMPDIR", dir_.string()}};
}

Result<ChildRun> ImageMagickPsd::writePsd(const std::filesystem::path& output) const {
  Result<ChildRun> run = runChild(convertArgs("psd:" + output.string()), environment(),
                                  dir_ / "convert.log");
  if (!run.ok()) return run;
  if (run.value().exitCode != 0) {
    return Status::ioError(describeFailure("convert writing " + output.string(), run.value()));
  }
  return run;
}

Result<ChildRun> ImageMagickPsd::readOnly() const {
  Result<ChildRun> run = runChild(convertArgs("null:"), environment(), dir_ / "convert.log");
  if (!run.ok()) return run;
  if (run.value().exitCode != 0) {
    return Status::ioError(describeFailure("convert reading the inputs", run.value()));
  }
  return run;
}

Status ImageMagickPsd::checkLayeredPsd(const std::filesystem::path& psd, int layers) const {
  Result<ChildRun> run = runChild({kIdentify, "-format", "%w %h %z %C\\n", psd.string()},
                                  environment(), dir_ / "identify.log");
  if (!run.ok()) return run.status();
  if (run.value().exitCode != 0) {
    return Status::corrupt(describeFailure("identify " + psd.string(), run.value()));
  }
  std::istringstream lines(run.value().log);
  std::string line;
  const std::string expected = std::to_string(size_) + " " + std::to_string(size_) + " 8 RLE";
  int frames = 0;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    if (line != expected) {
      return Status::corrupt(psd.string() + ": identify frame " + std::to_string(frames) +
                             " is '" + line + "', expected '" + expected + "'");
    }
    ++frames;
  }
  if (frames != layers + 1) {
    return Status::corrupt(psd.string() + ": identify sees " + std::to_string(frames) +
                           " frames, expected " + std::to_string(layers + 1) +
                           " (merged image + " + std::to_string(layers) + " layers)");
  }
  return Status::ok();
}

std::string ImageMagickPsd::commandLine(const std::filesystem::path& output) const {
  std::string line;
  for (const auto& [name, value] : environment()) line += name + "=" + value + " ";
  const std::vector<std::string> args = convertArgs("psd:" + output.string());
  // The inputs (after "convert -size WxH -depth 8") differ only by number: show the first
  // two and the last.
  const size_t firstInput = 5, lastInput = firstInput + inputs_.size() - 1;
  for (size_t i = 0; i < args.size(); ++i) {
    if (i > firstInput + 1 && i < lastInput) {
      if (i == firstInput + 2) line += "... ";
      continue;
    }
    line += args[i] + (i + 1 < args.size() ? " " : "");
  }
  return line;
}

}  // namespace slabfarm::bench
