# slabfarm_master: the master daemon's parts: the scheduler (pure logic: jobs, slabs, workers'
# liveness and credits; docs/master.md), the bundle store, the job assembler (results -> frames
# -> Proc -> PSD), the journal (SQLite in the spool: jobs resumed after a restart) and the socket
# loop (master_server.h), and its HTTP side (http_server.h: /metrics and the JSON API, docs/api.md).
# Headers are included by file name ("scheduler.h"): the folder is the target's PUBLIC include
# directory, for the socket loop, the CLI and tests/master.
# May use: base, settings, shaderhost, render, job, farm, proto.
file(GLOB MASTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(slabfarm_master STATIC ${MASTER_SOURCES})
target_include_directories(slabfarm_master PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slabfarm_master PUBLIC slabfarm_base slabfarm_settings slabfarm_shaderhost
                                             slabfarm_render slabfarm_job slabfarm_farm slabfarm_proto)
target_link_libraries(slabfarm_master PRIVATE PkgConfig::SQLITE3 PkgConfig::HTTPLIB)
slabfarm_warnings(slabfarm_master)
# The web monitor's page (monitor_page.h) takes the JSON API's documents.
target_link_libraries(slabfarm_master PUBLIC nlohmann_json::nlohmann_json)
