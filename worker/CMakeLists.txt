# slabfarm_worker: the worker's parts below the socket loop (docs/worker.md): scene bundles and
# their cache, shader identities, the slab runner over core's FrameRenderer. Its headers use
# core's types (Status, RenderSettings, SlabResult), so core is a PUBLIC link; libsodium
# (SHA-256) and nlohmann_json (glTF references) stay private.
file(GLOB WORKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(slabfarm_worker STATIC ${WORKER_SOURCES})
target_include_directories(slabfarm_worker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slabfarm_worker PUBLIC slabfarm_core
                                      PRIVATE PkgConfig::SODIUM nlohmann_json::nlohmann_json)
slabfarm_warnings(slabfarm_worker)
