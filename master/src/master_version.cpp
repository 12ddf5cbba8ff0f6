// masterVersion (master_version.h).
#include "master_version.h"

#ifndef SLABFARM_PROJECT_VERSION
#error "master/CMakeLists.txt gives this file SLABFARM_PROJECT_VERSION"
#endif

namespace slabfarm::master {

const char* masterVersion() { return SLABFARM_PROJECT_VERSION; }

}  // namespace slabfarm::master
