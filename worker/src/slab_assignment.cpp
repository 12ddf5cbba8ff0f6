// Reading a SlabAssignment (slab_assignment.h).
#include "slab_assignment.h"

#include <filesystem>

#include "slabfarm/job_settings_wire.h"
#include "slabfarm/relative_name.h"

namespace slabfarm::worker {

std::string requiredShaderName(const std::string& nameOrPath) {
  return shaderSpecIsPath(nameOrPath) ? std::filesystem::path(nameOrPath).stem().string() : nameOrPath;
}

Result<AssignedSlab> readAssignment(const v1::SlabAssignment& a) {
  AssignedSlab out;
  const std::optional<Sha256> bundle = sha256FromBytes(a.bundle().sha256());
  if (!bundle)
    return Status::invalidArgument("bundle sha256: " + std::to_string(a.bundle().sha256().size()) +
                                   " bytes, expected 32");
  out.bundle = *bundle;
  out.bundleSize = a.bundle().size();
  if (!a.bundle().manifest_sha256().empty()) {
    out.manifest = sha256FromBytes(a.bundle().manifest_sha256());
    if (!out.manifest)
      return Status::invalidArgument("bundle manifest_sha256: " + std::to_string(a.bundle().manifest_sha256().size()) +
                                     " bytes, expected 32");
    out.manifestSize = a.bundle().manifest_size();
  }
  out.slabIndex = a.slab_index();
  out.attempt = a.attempt();

  SlabTask& t = out.task;
  t.jobId = a.job_id();
  t.frame = a.frame();
  t.y0 = a.y0();
  t.y1 = a.y1();
  t.outputFileName = a.output_name();
  Result<RenderSettings> settings = jobSettingsFromWire(a.settings());
  if (!settings.ok()) return settings.status();
  t.settings = std::move(settings).value();
  // Each shader as the master's copy is: the same bytes, by SHA-256.
  for (const v1::ShaderUse& use : a.settings().shaders()) {
    const std::optional<Sha256> sha = sha256FromBytes(use.sha256());
    if (!sha)
      return Status::invalidArgument("shader " + quotedName(use.name()) + ": sha256 of " +
                                     std::to_string(use.sha256().size()) + " bytes, expected 32");
    t.requiredShaders.push_back({requiredShaderName(use.name()), *sha, ""});
  }
  return out;
}

}  // namespace slabfarm::worker
