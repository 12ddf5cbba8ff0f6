# slabfarm_master: the master daemon's parts. So far the scheduler (pure logic: jobs, slabs,
# workers' liveness and credits; docs/master.md); the socket loop and the assembler join later.
# Headers are included by file name ("scheduler.h"): the folder is the target's PUBLIC include
# directory, for the socket loop, the CLI and tests/master.
add_library(slabfarm_master STATIC
  src/job_spec.cpp
  src/job_state.cpp
  src/scheduler.cpp
  src/worker_registry.cpp)
target_include_directories(slabfarm_master PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Only Status/Result (slabfarm/status.h) so far; the assembler will need the rest of core.
target_link_libraries(slabfarm_master PUBLIC slabfarm_core)
slabfarm_warnings(slabfarm_master)
