// BuildInfo: what a slabfarm process says about its own build — version, git commit, build
// type (base's version.h), the Embree ISA its renderer runs, and the wire libraries' versions
// (proto's library_versions.h). `slabfarm --version` prints it, a worker's hello carries the
// version and commit, the master's status reports it (docs/packaging.md "Version").
// The ISA is the caller's: it comes from the renderer (rayTracingIsa), which farm does not link.
// Plain values and pure functions: thread-safe.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace slabfarm {

struct BuildInfo {
  std::string version;     // "0.1.0"
  std::string gitCommit;   // "ea26b33[-dirty]" or "unknown"
  std::string buildType;   // "RelWithDebInfo"
  std::string embreeIsa;   // "avx2"; "unknown" when the device could not be made
  std::string zmqVersion;  // libzmq as loaded
  std::string protobufVersion;
};

// This process's build, with the ISA the renderer reported (empty: "unknown").
BuildInfo thisBuild(const std::string& embreeIsa);

// (name, value) in print order: version, commit, build_type, embree_isa, libzmq, protobuf.
// The names are the `--version` lines' and the `--version --json` object's keys.
std::vector<std::pair<std::string, std::string>> buildInfoFields(const BuildInfo& info);

}  // namespace slabfarm
