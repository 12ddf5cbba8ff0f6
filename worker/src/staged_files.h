// Staged files: what the layer shaders wrote into a slab's staging folder (the folder their
// shaderFullPSDName points into on a worker), read back to travel with the slab result and be
// written beside the real PSD on the master (docs/shader-api.md). Only regular files are taken; a
// link, a device, a pipe or a socket fails the slab, as do the caps below.
// Pure function of the folder; thread-safe.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "slabfarm/status.h"

namespace slabfarm::worker {

struct StagedFile {
  std::string relativeName;     // '/'-separated, relative to the staging folder (= the PSD's folder)
  std::vector<uint8_t> bytes;
};

struct StagedFileLimits {
  uint64_t maxFileBytes = uint64_t(256) << 20;
  uint64_t maxTotalBytes = uint64_t(1) << 30;
  uint32_t maxFiles = 1024;
};

// Every regular file below `dir` (sub-folders included) except `skipName` at the top, sorted by
// name. Errors name the file and the staging folder: "staging folder /x: 'a.lnk': a symbolic link".
Result<std::vector<StagedFile>> collectStagedFiles(const std::filesystem::path& dir, const std::string& skipName,
                                                   const StagedFileLimits& limits = {});

}  // namespace slabfarm::worker
