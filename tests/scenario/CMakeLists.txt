# Scenario loader, crazyflies.yaml import, inputs/replay, runner outputs, fuzzing, shipped scenarios.
derg_add_test(test_scenario test_loader.cpp test_crazyflies.cpp test_run.cpp test_inputs_events.cpp test_session.cpp
              test_first_contact.cpp test_governor_settings.cpp test_measurement_error.cpp test_history.cpp
              test_movers.cpp
              LIBS derg::scenario TIMEOUT 120)
derg_add_test(test_scenario_fuzz test_fuzz.cpp LIBS derg::scenario TIMEOUT 300)
# Falsifier and soak: each well under 30 s of wall time on one core.
derg_add_test(test_scenario_falsify test_falsify.cpp LIBS derg::scenario TIMEOUT 180)
derg_add_test(test_scenario_soak test_soak.cpp LIBS derg::scenario TIMEOUT 180)
# Liveness: the swap workload and the shipped scenarios arrive with both protocols.
derg_add_test(test_arrival test_arrival.cpp LIBS derg::scenario TIMEOUT 600)
# Shipped scenarios. OpenMP threads sleep instead of spinning while they wait: on a shared
# machine with more runnable threads than cores, spinning makes the large swarm 5-10x slower.
add_executable(test_scenario_shipped test_shipped.cpp)
target_link_libraries(test_scenario_shipped PRIVATE derg::scenario GTest::gtest_main derg_warnings)
target_compile_definitions(test_scenario_shipped PRIVATE
  DERG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DERG_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
gtest_discover_tests(test_scenario_shipped DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 LABELS scenario ENVIRONMENT OMP_WAIT_POLICY=passive)
# Vehicle types (docs/theory.md §16): the F450 and hexrotor scenarios, per DSM.
derg_add_test(test_vehicles test_vehicles.cpp LIBS derg::scenario TIMEOUT 300)
