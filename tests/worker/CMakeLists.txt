# slabfarm_worker_tests: the worker (docs/worker.md) — relative names, the bundle cache, shader
# identities, staged files, the slab runner (the bundled idfile shader, determinism), bundle
# fetching, and the socket loop against
# a fake master on loopback (worker_daemon_test.cpp).
include(GoogleTest)
file(GLOB WORKER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm_worker_tests ${WORKER_TEST_SOURCES})
target_link_libraries(slabfarm_worker_tests PRIVATE slabfarm_worker GTest::gtest nlohmann_json::nlohmann_json)
# The daemon's slow-slab tests load the render phase's probe plug-in (tests/abi), which sleeps
# in every FillLayers call when asked to.
add_dependencies(slabfarm_worker_tests abi_fill_test_shader)
target_compile_definitions(slabfarm_worker_tests PRIVATE
  "SLABFARM_TEST_SHADER_DIR=\"$<TARGET_FILE_DIR:abi_fill_test_shader>\"")
# The misbehaving shaders of the slab process's tests (sandbox_test_shader.c: crash, hang, hog),
# in a folder of their own: never beside the bundled shaders, and out of the other tests' way.
set(SLABFARM_SANDBOX_SHADER_DIR ${CMAKE_BINARY_DIR}/lib/sandbox-test-shaders)
foreach(variant crash hang hog)
  string(TOUPPER "${variant}" upper)
  slabfarm_test_plugin(sandbox_test_shader_${variant} sandbox_test_shader.c sandbox_${variant})
  target_compile_definitions(sandbox_test_shader_${variant} PRIVATE SANDBOX_VARIANT=SANDBOX_${upper})
  set_target_properties(sandbox_test_shader_${variant} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SLABFARM_SANDBOX_SHADER_DIR})
  add_dependencies(slabfarm_worker_tests sandbox_test_shader_${variant})
endforeach()
target_compile_definitions(slabfarm_worker_tests PRIVATE "SLABFARM_SANDBOX_SHADER_DIR=\"${SLABFARM_SANDBOX_SHADER_DIR}\"")
slabfarm_warnings(slabfarm_worker_tests)
gtest_discover_tests(slabfarm_worker_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
