# slabfarm_worker_tests: the worker (docs/worker.md) — relative names, the bundle cache, shader
# identities, staged files, the slab runner (the bundled idfile shader, determinism), bundle
# fetching, and the socket loop against
# a fake master on loopback (worker_daemon_test.cpp).
include(GoogleTest)
file(GLOB WORKER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm_worker_tests ${WORKER_TEST_SOURCES})
target_link_libraries(slabfarm_worker_tests PRIVATE slabfarm_worker GTest::gtest_main nlohmann_json::nlohmann_json)
# The daemon's slow-slab tests load the render phase's probe plug-in (tests/abi), which sleeps
# in every FillLayers call when asked to.
add_dependencies(slabfarm_worker_tests abi_fill_test_shader)
target_compile_definitions(slabfarm_worker_tests PRIVATE
  "SLABFARM_TEST_SHADER_DIR=\"$<TARGET_FILE_DIR:abi_fill_test_shader>\"")
slabfarm_warnings(slabfarm_worker_tests)
gtest_discover_tests(slabfarm_worker_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
