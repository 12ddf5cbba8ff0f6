# slabfarm_farm_tests: the farm library's own parts (farm/), tested without a daemon: the
# slab-result layout both ways (encode on the worker's side, decode and every refusal on the
# master's), through the wire codec.
include(GoogleTest)
file(GLOB FARM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm_farm_tests ${FARM_TEST_SOURCES})
target_link_libraries(slabfarm_farm_tests PRIVATE slabfarm_farm GTest::gtest_main)
slabfarm_warnings(slabfarm_farm_tests)
gtest_discover_tests(slabfarm_farm_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
