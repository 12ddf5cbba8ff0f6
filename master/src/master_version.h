// The master's version as /api/v1/status reports it (docs/api.md).
// TODO(integrator): switch to slabfarm/version.h (core/base) once it is merged; until then the
// CMake project's VERSION, given to this file alone as a compile definition (master/CMakeLists.txt).
// Thread contract: a pure function.
#pragma once

namespace slabfarm::master {

const char* masterVersion();  // "0.1.0"

}  // namespace slabfarm::master
