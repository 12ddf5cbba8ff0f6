# slabfarm_master_tests: the scheduler with a fake clock (no sockets, deterministic), the socket
# loop over loopback (FarmClient from slabfarm_client as the client of the bundle tests), and the load test.
# slabfarm_master_load (load/): the load scenario (simulated workers, status pollers, the run
# and its report), shared by the load test and bench/master_load.cpp.
file(GLOB MASTER_LOAD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/load/*.cpp)
add_library(slabfarm_master_load STATIC ${MASTER_LOAD_SOURCES})
target_include_directories(slabfarm_master_load PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slabfarm_master_load PUBLIC slabfarm_master)
slabfarm_warnings(slabfarm_master_load)

file(GLOB MASTER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm_master_tests ${MASTER_TEST_SOURCES})
target_link_libraries(slabfarm_master_tests PRIVATE slabfarm_master slabfarm_master_load slabfarm_client GTest::gtest_main
                                            PkgConfig::SQLITE3  # job_owner_journal_test writes an older journal
                                            PkgConfig::HTTPLIB)  # master_http_test's HTTP clients
slabfarm_warnings(slabfarm_master_tests)
gtest_discover_tests(slabfarm_master_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
