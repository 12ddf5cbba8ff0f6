# slabfarm_client: what a farm client does (docs/farm.md) — sends a job's settings, packs and
# uploads the scene bundle, talks to the master over a DEALER (submit, status, cancel, workers,
# watch), and shows a job's progress. Used by the CLI's submit, status, cancel and workers
# commands and by `slabfarm render -j N`. Headers by file name ("farm_client.h"): the folder is
# the PUBLIC include directory. Its headers name core types only (Status, RenderSettings), so
# farm (the bundle format) and proto (the messages) are PRIVATE links. It never links the worker
# or the renderer.
# May use: base, settings, farm, proto.
file(GLOB CLIENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(slabfarm_client STATIC ${CLIENT_SOURCES})
target_include_directories(slabfarm_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slabfarm_client PUBLIC slabfarm_base slabfarm_settings PRIVATE slabfarm_farm slabfarm_proto)
slabfarm_warnings(slabfarm_client)
