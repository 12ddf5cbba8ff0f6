# slabfarm_proto_tests: the wire codec (docs/protocol.md): round trips of every message kind,
# every decode error, random input, a real ROUTER/DEALER pair on loopback, ZMQ_MAXMSGSIZE.
file(GLOB PROTO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slabfarm_proto_tests ${PROTO_TEST_SOURCES})
target_link_libraries(slabfarm_proto_tests PRIVATE slabfarm_proto GTest::gtest_main)
slabfarm_warnings(slabfarm_proto_tests)
gtest_discover_tests(slabfarm_proto_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
