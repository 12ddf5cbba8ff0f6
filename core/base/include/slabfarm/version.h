// The build's identity: the project version (CMake's project()), the git commit the sources
// came from, and the build type, as `slabfarm --version` prints them and a worker's hello sends
// them (docs/packaging.md "Version"). The version and build type are fixed at configure time;
// the commit is written by a build step on every build (`git describe --always --dirty` of the
// source tree), "unknown" outside a git checkout (a tarball, a container build without .git),
// or whatever -DSLABFARM_GIT_COMMIT=... gave the configure.
// Pure functions over constants: thread-safe.
#pragma once

#include <string>

namespace slabfarm {

std::string slabfarmVersion();    // "0.1.0"
std::string slabfarmGitCommit();  // "ea26b33", "ea26b33-dirty", "v0.1.0-3-gea26b33" or "unknown"
std::string slabfarmBuildType();  // "RelWithDebInfo", "Debug", ...
// "slabfarm 0.1.0 (ea26b33)": both in one string, a worker's WorkerHello.build_id.
std::string slabfarmBuildId();

}  // namespace slabfarm
