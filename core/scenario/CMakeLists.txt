# derg::scenario — scenario YAML, crazyflies.yaml import, target scripts, input recording and
# replay, headless runner with CSV/JSON outputs. Links derg::core and yaml-cpp.
add_library(derg_scenario STATIC
  yaml_read.cpp loader.cpp crazyflies.cpp inputs.cpp session.cpp runner.cpp default_scenario.cpp swap_workload.cpp crossing_workload.cpp
  falsify.cpp soak.cpp history.cpp)
add_library(derg::scenario ALIAS derg_scenario)
target_link_libraries(derg_scenario PUBLIC derg::core yaml-cpp::yaml-cpp PRIVATE derg_warnings)

# The default scenario is embedded from assets/scenarios/default.yaml (regenerated when it changes).
set(DERG_DEFAULT_YAML ${PROJECT_SOURCE_DIR}/assets/scenarios/default.yaml)
set(DERG_DEFAULT_HDR ${CMAKE_CURRENT_BINARY_DIR}/generated/default_scenario_text.inc)
add_custom_command(OUTPUT ${DERG_DEFAULT_HDR}
  COMMAND ${CMAKE_COMMAND} -DIN=${DERG_DEFAULT_YAML} -DOUT=${DERG_DEFAULT_HDR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${DERG_DEFAULT_YAML} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding assets/scenarios/default.yaml")
target_sources(derg_scenario PRIVATE ${DERG_DEFAULT_HDR})
target_include_directories(derg_scenario PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
