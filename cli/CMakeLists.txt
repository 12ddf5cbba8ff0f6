# The `slabfarm` front end: parses options, wires parts, nothing else.
# May use: base, psd, scene, settings, render, job, farm, client, master, worker.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm ${CLI_SOURCES})
# The farm's commands (farm_commands.cpp, local_farm.cpp) run the master, the worker daemon and
# the client library.
target_link_libraries(slabfarm PRIVATE slabfarm_base slabfarm_psd slabfarm_scene slabfarm_settings slabfarm_render slabfarm_job slabfarm_farm
                                       slabfarm_client slabfarm_master slabfarm_worker
                                       CLI11::CLI11 nlohmann_json::nlohmann_json)
slabfarm_warnings(slabfarm)
