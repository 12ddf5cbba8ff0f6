# slabfarm_farm_tests: the farm library's own parts (farm/), tested without a daemon: the
# slab-result layout both ways (encode on the worker's side, decode and every refusal on the
# master's), through the wire codec; the job settings on the wire; scene bundles (glTF and OBJ
# scenes with their references, hostile archives). Scenes on disk come from the worker tests'
# support file, which uses only the farm library.
include(GoogleTest)
file(GLOB FARM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm_farm_tests ${FARM_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/../worker/worker_test_support.cpp)
target_include_directories(slabfarm_farm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../worker)
target_link_libraries(slabfarm_farm_tests PRIVATE slabfarm_farm GTest::gtest_main nlohmann_json::nlohmann_json)
slabfarm_warnings(slabfarm_farm_tests)
gtest_discover_tests(slabfarm_farm_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
