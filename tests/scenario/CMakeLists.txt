# Scenario loader, crazyflies.yaml import, inputs/replay, runner outputs, fuzzing, shipped scenarios.
if(TARGET derg::scenario)
  derg_add_test(test_scenario test_loader.cpp test_crazyflies.cpp test_run.cpp test_flight_modes.cpp test_inputs_events.cpp test_first_contact.cpp
                LIBS derg::scenario TIMEOUT 120)
  derg_add_test(test_scenario_fuzz test_fuzz.cpp LIBS derg::scenario TIMEOUT 300)
  # Shipped scenarios. OpenMP threads sleep instead of spinning while they wait: on a shared
  # machine with more runnable threads than cores, spinning makes the large swarm 5-10x slower.
  add_executable(test_scenario_shipped test_shipped.cpp)
  target_link_libraries(test_scenario_shipped PRIVATE derg::scenario GTest::gtest_main derg_warnings)
  target_compile_definitions(test_scenario_shipped PRIVATE
    DERG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DERG_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  gtest_discover_tests(test_scenario_shipped DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 300 LABELS scenario ENVIRONMENT OMP_WAIT_POLICY=passive)
  # The command line: validate and run through the derg executable.
  if(TARGET derg)
    file(GLOB DERG_SHIPPED_SCENARIOS ${PROJECT_SOURCE_DIR}/assets/scenarios/*.yaml)
    add_test(NAME cli_validate_shipped COMMAND derg validate ${DERG_SHIPPED_SCENARIOS})
    add_test(NAME cli_validate_rejects_bad
             COMMAND derg validate ${PROJECT_SOURCE_DIR}/tests/data/bad/unknown_field.yaml)
    set_tests_properties(cli_validate_rejects_bad PROPERTIES WILL_FAIL TRUE)
    add_test(NAME cli_run_default
             COMMAND derg run --out ${CMAKE_CURRENT_BINARY_DIR}/cli-default --duration 3 --quiet
                     --fail-on-violation)
    add_test(NAME cli_run_inputs_v2
             COMMAND derg run --out ${CMAKE_CURRENT_BINARY_DIR}/cli-inputs --duration 4 --quiet
                     --inputs ${CMAKE_CURRENT_SOURCE_DIR}/inputs_v2.csv --fail-on-violation)
    add_test(NAME cli_run_invalid_writes_nothing
             COMMAND ${CMAKE_COMMAND} -DDERG=$<TARGET_FILE:derg>
                     -DSCENARIO=${PROJECT_SOURCE_DIR}/tests/data/bad/unknown_field.yaml
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-invalid
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/run_invalid.cmake)
  endif()
endif()
