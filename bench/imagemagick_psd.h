// ImageMagickPsd: ImageMagick 6's real convert writing a layered RLE PSD, the reference the
// PSD writer benchmark is measured against, plus an identify-based check of any PSD.
//
// prepare() does everything that must not be timed, once: it writes each image as a raw
// interleaved 8-bit `rgba:` file (the cheapest input convert has: no header to parse, nothing
// to decompress, only a widen into its Q16 pixel cache) and a policy.xml that lets a job this
// size past Debian's resource limits (why and how: imagemagick_psd.cpp). A timed writePsd()
// is one convert process, and its time includes: exec and start-up (~30 ms), reading the
// layers + 1 raw files (from the page cache: they were just written) into the pixel cache,
// building and RLE-encoding the PSD, writing it (to the page cache, no fsync) and exit.
// readOnly() times the same process writing nothing, the part of that which is not PSD work.
// Always /usr/bin/convert: /usr/local/bin/convert on these machines is a stand-in script.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "bench_layers.h"
#include "child_process.h"
#include "slabfarm/status.h"

namespace slabfarm::bench {

class ImageMagickPsd {
 public:
  // dir must exist and belong to the benchmark: inputs, the policy and any pixel-cache spill
  // files of convert go there. The composite becomes the PSD's first image (IM's merged
  // image), the layers the following ones, bottom-most first.
  static Result<ImageMagickPsd> prepare(const std::filesystem::path& dir,
                                        const RgbaPlanes& composite,
                                        const std::vector<RgbaPlanes>& layers);

  // One convert run writing output as an RLE PSD; an error if convert fails (its exit code
  // is the only sign when its pixel cache runs out: it then writes a PSD of the images it
  // managed to read, so callers must also checkLayeredPsd the result).
  Result<ChildRun> writePsd(const std::filesystem::path& output) const;
  // The same convert reading the same inputs into its pixel cache, then writing nothing.
  Result<ChildRun> readOnly() const;

  // identify must see layers + 1 frames (merged image first), each size x size at 8 bits
  // and RLE-compressed; otherwise an error naming what it saw.
  Status checkLayeredPsd(const std::filesystem::path& psd, int layers) const;

  // The timed command as a shell line, for the report.
  std::string commandLine(const std::filesystem::path& output) const;
  uint64_t inputBytes() const { return inputBytes_; }

 private:
  std::vector<std::string> convertArgs(const std::string& output) const;
  std::vector<std::pair<std::string, std::string>> environment() const;

  std::filesystem::path dir_;
  uint32_t size_ = 0;
  std::vector<std::filesystem::path> inputs_;  // composite first
  uint64_t inputBytes_ = 0;
};

}  // namespace slabfarm::bench
