// SlabAssignment -> what the slab runner takes: the master's message read into core's types.
// The settings and shaders are read by jobSettingsFromWire (farm's job_settings_wire.h, the
// conversion the master wrote them with); each shader also carries the master's SHA-256
// (docs/worker.md, "The socket loop").
// Pure functions of the message; thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shader_inventory.h"
#include "slab_runner.h"
#include "slabfarm/sha256.h"
#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::worker {

struct AssignedSlab {
  SlabTask task;            // scenePath and stagingRoot are the caller's to fill
  Sha256 bundle{};          // BundleRef.sha256
  uint64_t bundleSize = 0;  // BundleRef.size
  // BundleRef.manifest_sha256/_size: the bundle as a manifest of blobs (docs/bundles.md); absent
  // from an older master, whose archive is fetched whole (bundle_fetch.h, BundleCache).
  std::optional<Sha256> manifest;
  uint64_t manifestSize = 0;
  uint32_t slabIndex = 0;
  uint32_t attempt = 0;
};

// The assignment's fields checked and converted. Errors are one line, naming the field:
// "bundle sha256: 5 bytes, expected 32", "setting 'subpixels' = '9': must be 1..8",
// "setting 'sparkle' = '1': unknown setting 'sparkle'", "shader 'glow': sha256 of 3 bytes,
// expected 32", "shader: no name".
// The task's field rules (job id, rows, output name) are SlabRunner::run's.
Result<AssignedSlab> readAssignment(const v1::SlabAssignment& assignment);

// The identity a ShaderUse requires: its name as this worker's files are named (a name given
// as a file, "/studio/glow_v2.so", is the worker's own glow_v2.so, as SlabRunner loads it).
std::string requiredShaderName(const std::string& nameOrPath);

}  // namespace slabfarm::worker
