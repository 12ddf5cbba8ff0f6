# The farm's client side and the farm end to end (docs/farm.md):
# - slabfarm_client_tests: FarmClient against a fake master (a ROUTER in the test on loopback;
#   the submit's settings read as the master reads them), the progress display;
# - farm_e2e: pytest over the real binary — `render -j N` byte-identical to `--workers 0`, a
#   master with two workers and `submit --wait`, status/workers --json, cancel, a failing job
#   beside a good one, a worker SIGKILLed mid-frame, a master SIGKILLed mid-job resuming it from
#   its journal (test_journal.py) with the waiting client following it, the chaos test (workers
#   killed every few seconds and the master once during a 60-frame job, test_chaos.py), and
#   `systemd-analyze verify` of deploy/.
include(GoogleTest)
file(GLOB CLIENT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
add_executable(slabfarm_client_tests ${CLIENT_TEST_SOURCES})
target_link_libraries(slabfarm_client_tests PRIVATE slabfarm_client slabfarm_farm slabfarm_proto GTest::gtest_main)
slabfarm_warnings(slabfarm_client_tests)
gtest_discover_tests(slabfarm_client_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_test(NAME farm_e2e
         COMMAND ${SLABFARM_VENV_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_LIST_DIR})
set_tests_properties(farm_e2e PROPERTIES
  TIMEOUT 600
  ENVIRONMENT "SLABFARM_BIN=$<TARGET_FILE:slabfarm>;SLABFARM_DEPLOY_DIR=${CMAKE_SOURCE_DIR}/deploy;MONITOR_PAGE_DEMO_BIN=$<TARGET_FILE:monitor_page_demo>")
