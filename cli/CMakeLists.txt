# The `slabfarm` front end: parses options, wires parts, nothing else.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm ${CLI_SOURCES})
target_link_libraries(slabfarm PRIVATE slabfarm_core CLI11::CLI11 nlohmann_json::nlohmann_json)
slabfarm_warnings(slabfarm)
