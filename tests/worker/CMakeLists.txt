# slabfarm_worker_tests: the worker's parts below the socket loop (docs/worker.md) — relative
# names, scene bundles (glTF and OBJ scenes, hostile archives), the bundle cache, shader
# identities, staged files and the slab runner (the bundled idfile shader, determinism).
include(GoogleTest)
file(GLOB WORKER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm_worker_tests ${WORKER_TEST_SOURCES})
target_link_libraries(slabfarm_worker_tests PRIVATE slabfarm_worker GTest::gtest_main nlohmann_json::nlohmann_json)
slabfarm_warnings(slabfarm_worker_tests)
gtest_discover_tests(slabfarm_worker_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
