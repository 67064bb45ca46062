# core/dds: the agents' step without a transport, equal to derg run (no network).
derg_add_test(test_dds_local test_agent_core.cpp LIBS derg::dds derg::scenario TIMEOUT 120)
# derg swarm --dds: agent processes over Cyclone DDS on loopback only (docs/dds.md); each test
# uses its own domain (61-66), kills its process group when its time runs out and runs alone
# (RUN_SERIAL) so that 17 processes do not share the cores with other tests.
add_executable(test_dds_swarm test_dds_swarm.cpp)
target_link_libraries(test_dds_swarm PRIVATE derg::dds derg::scenario GTest::gtest_main derg_warnings)
target_compile_definitions(test_dds_swarm PRIVATE DERG_EXE="$<TARGET_FILE:derg>"
  DERG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DERG_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(test_dds_swarm derg)
gtest_discover_tests(test_dds_swarm DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE LABELS dds ENVIRONMENT OMP_WAIT_POLICY=passive)
# derg gui --dds, its data side: dds::SwarmViewer against a free-running swarm of three agent
# processes flying until stopped (domains 73 and 75), killed with its process group at the end.
add_executable(test_dds_viewer test_dds_viewer.cpp)
target_link_libraries(test_dds_viewer PRIVATE derg::dds derg::scenario GTest::gtest_main derg_warnings)
target_compile_definitions(test_dds_viewer PRIVATE DERG_EXE="$<TARGET_FILE:derg>"
  DERG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DERG_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(test_dds_viewer derg)
gtest_discover_tests(test_dds_viewer DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE LABELS dds ENVIRONMENT OMP_WAIT_POLICY=passive)
