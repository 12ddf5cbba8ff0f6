// The writer's sample document: a small layered PSD that exercises the writer's features
// (blend modes, a group, a Unicode name, a hidden and a half-opaque layer, partial rectangles)
// with a composite computed from the layers, so any reader can be checked against it.
// Reentrant.
#pragma once

#include <filesystem>

#include "slabfarm/psd_writer.h"
#include "slabfarm/status.h"

namespace slabfarm {

// REQUIRES: size >= 16. depth 8, 16 or 32.
Status writeSamplePsd(const std::filesystem::path& path, uint32_t size, int depth,
                      const PsdWriteOptions& options = {});

}  // namespace slabfarm
