# slabfarm_worker: the worker daemon (docs/worker.md): the bundle cache and bundle fetching, the
# shaders this worker offers, staged shader files, the slab runner over core's FrameRenderer, and
# the socket loop (worker_daemon.h) speaking the farm protocol through slabfarm_proto. Its
# headers use core's types (Status, RenderSettings, SlabResult) and the protocol's messages, so
# its links are PUBLIC.
# May use: base, scene, settings, shaderhost, render, farm, proto.
file(GLOB WORKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(slabfarm_worker STATIC ${WORKER_SOURCES})
target_include_directories(slabfarm_worker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slabfarm_worker PUBLIC slabfarm_base slabfarm_scene slabfarm_settings slabfarm_shaderhost
                                             slabfarm_render slabfarm_farm slabfarm_proto)
slabfarm_warnings(slabfarm_worker)
