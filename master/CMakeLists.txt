# slabfarm_master: the master daemon's parts: the scheduler (pure logic: jobs, slabs, workers'
# liveness and credits; docs/master.md), the bundle store, the job assembler (results -> frames
# -> Proc -> PSD) and the socket loop (master_server.h).
# Headers are included by file name ("scheduler.h"): the folder is the target's PUBLIC include
# directory, for the socket loop, the CLI and tests/master.
add_library(slabfarm_master STATIC
  src/bundle_store.cpp
  src/job_assembler.cpp
  src/master_server.cpp
  src/job_spec.cpp
  src/job_state.cpp
  src/scheduler.cpp
  src/worker_registry.cpp)
target_include_directories(slabfarm_master PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slabfarm_master PUBLIC slabfarm_base slabfarm_psd slabfarm_settings slabfarm_shaderhost
                                             slabfarm_job slabfarm_farm slabfarm_proto)
slabfarm_warnings(slabfarm_master)
