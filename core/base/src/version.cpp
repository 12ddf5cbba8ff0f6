// The build's identity (version.h). The version and build type are compile definitions of this
// file (core/base/CMakeLists.txt); the commit lives in the generated git_commit.cpp, the only
// object rebuilt when the checkout's commit changes.
#include "slabfarm/version.h"

#ifndef SLABFARM_PROJECT_VERSION
#error "SLABFARM_PROJECT_VERSION must be defined (core/base/CMakeLists.txt)"
#endif
#ifndef SLABFARM_BUILD_TYPE
#error "SLABFARM_BUILD_TYPE must be defined (core/base/CMakeLists.txt)"
#endif

namespace slabfarm {

const char* generatedGitCommit();  // ${CMAKE_BINARY_DIR}/generated/git_commit.cpp

std::string slabfarmVersion() { return SLABFARM_PROJECT_VERSION; }
std::string slabfarmGitCommit() { return generatedGitCommit(); }
std::string slabfarmBuildType() { return SLABFARM_BUILD_TYPE; }
std::string slabfarmBuildId() { return "slabfarm " + slabfarmVersion() + " (" + slabfarmGitCommit() + ")"; }

}  // namespace slabfarm
