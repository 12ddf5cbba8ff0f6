# slabfarm_master_tests: the scheduler with a fake clock (no sockets, deterministic); the socket
# loop on loopback, with FarmClient (slabfarm_client) as the client of the bundle tests.
file(GLOB MASTER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm_master_tests ${MASTER_TEST_SOURCES})
target_link_libraries(slabfarm_master_tests PRIVATE slabfarm_master slabfarm_client GTest::gtest_main)
slabfarm_warnings(slabfarm_master_tests)
gtest_discover_tests(slabfarm_master_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
