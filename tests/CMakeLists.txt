# Unit tests (one gtest binary), test tools, and the conformance suite (external readers).
include(GoogleTest)

file(GLOB UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(slabfarm_unit_tests ${UNIT_SOURCES})
target_link_libraries(slabfarm_unit_tests PRIVATE ${SLABFARM_CORE_LIBRARIES} GTest::gtest_main GTest::gmock
                                                  OpenImageIO::OpenImageIO)
# Unit tests may use the libraries' private headers (docs/conventions.md).
file(GLOB SLABFARM_CORE_PRIVATE_DIRS LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/core/*/src)
target_include_directories(slabfarm_unit_tests PRIVATE ${SLABFARM_CORE_PRIVATE_DIRS})
# Where the docs are: render_settings_doc_test compares docs/render-settings.md with the table.
target_compile_definitions(slabfarm_unit_tests PRIVATE "SLABFARM_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")
slabfarm_warnings(slabfarm_unit_tests)
gtest_discover_tests(slabfarm_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The C API's own tests: EILayers.h as C99, a plug-in written in C (tests/abi/CMakeLists.txt).
add_subdirectory(abi)

# The farm's own test binaries, one per folder they test (proto/, master/, worker/, the client
# in farm/, the farm library in farmlib/).
foreach(part proto master worker farm farmlib)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

# The libFuzzer targets, in a clang build of their own (SLABFARM_FUZZ, docs/fuzzing.md).
if(SLABFARM_FUZZ)
  add_subdirectory(fuzz)
endif()

# psdgen: writes a PSD from a JSON description (tests/tools/psdgen.cpp), for the Python tests.
add_executable(psdgen ${CMAKE_CURRENT_SOURCE_DIR}/tools/psdgen.cpp)
target_link_libraries(psdgen PRIVATE slabfarm_psd nlohmann_json::nlohmann_json)
slabfarm_warnings(psdgen)

# monitor_page_demo: the master's web monitor page from JSON documents in files
# (tests/tools/monitor_page_demo.cpp), for the Chromium checks of tests/farm/test_monitor.py.
add_executable(monitor_page_demo ${CMAKE_CURRENT_SOURCE_DIR}/tools/monitor_page_demo.cpp)
target_link_libraries(monitor_page_demo PRIVATE slabfarm_master)
slabfarm_warnings(monitor_page_demo)

add_test(NAME conformance
         COMMAND ${SLABFARM_VENV_PYTHON} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/conformance
                 --ignore=${CMAKE_CURRENT_SOURCE_DIR}/conformance/test_editors.py)
set_tests_properties(conformance PROPERTIES
  TIMEOUT 900
  ENVIRONMENT "SLABFARM_BIN=$<TARGET_FILE:slabfarm>;PSDGEN_BIN=$<TARGET_FILE:psdgen>;CONVERT_BIN=/usr/bin/convert")

# GIMP 2.10 and Krita 5.1 as readers (docs/editors.md; `scripts/setup --test` installs them):
# a test of its own, as the editors take about a minute, so it runs beside the rest under -j2.
add_test(NAME editors_conformance
         COMMAND ${SLABFARM_VENV_PYTHON} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/conformance/test_editors.py)
set_tests_properties(editors_conformance PROPERTIES
  TIMEOUT 900
  ENVIRONMENT "SLABFARM_BIN=$<TARGET_FILE:slabfarm>;PSDGEN_BIN=$<TARGET_FILE:psdgen>")

# End-to-end render suite (tests/render, docs/testing-render.md): ground truths, the layer
# identity, slab/thread determinism, the Assimp sample models, the demo's PSD.
add_test(NAME render_e2e
         COMMAND ${SLABFARM_VENV_PYTHON} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/render)
set_tests_properties(render_e2e PROPERTIES
  TIMEOUT 900
  ENVIRONMENT "SLABFARM_BIN=$<TARGET_FILE:slabfarm>")

# The Cycles peer benchmark (bench/peer, docs/benchmarks.md "bench/peer") at 160x90 where
# Blender is installed (`scripts/setup --test`), and its skip without Blender.
add_test(NAME bench_peer
         COMMAND ${SLABFARM_VENV_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/bench)
set_tests_properties(bench_peer PROPERTIES
  TIMEOUT 300
  ENVIRONMENT "BENCH_RENDER_BIN=$<TARGET_FILE:bench_render>")

# The library graph against docs/architecture.md and the CMake links (tests/architecture).
add_test(NAME architecture_deps
         COMMAND ${SLABFARM_VENV_PYTHON} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/architecture)
set_tests_properties(architecture_deps PROPERTIES TIMEOUT 120)

# The Python client (python/, docs/python-client.md): its generated protobuf module and settings
# types in sync with proto/ and the binary, and the package installed by pip into a fresh venv
# against a real master and worker (skips with a message when pip cannot reach PyPI).
add_test(NAME python_client
         COMMAND ${SLABFARM_VENV_PYTHON} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/python)
set_tests_properties(python_client PROPERTIES
  TIMEOUT 600
  ENVIRONMENT "SLABFARM_BIN=$<TARGET_FILE:slabfarm>")
