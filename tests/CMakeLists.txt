# GoogleTest suite, run through ctest. Each sub-folder mirrors a part of the source tree.
include(GoogleTest)

# derg_add_test(NAME SOURCES... [LIBS ...] [LABELS ...] [TIMEOUT s])
function(derg_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE derg::core GTest::gtest_main ${T_LIBS} derg_warnings)
  target_compile_definitions(${name} PRIVATE
    DERG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DERG_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  set(env "OMP_WAIT_POLICY=passive")
  if(DERG_SANITIZE)
    # Instrumented code runs several times slower: scale every timeout.
    math(EXPR T_TIMEOUT "${T_TIMEOUT} * 5")
    # Mesa's driver is unloaded at exit, so LeakSanitizer cannot name (or suppress) its
    # process-lifetime allocations: leak checking is off for the tests that use GL; address and
    # undefined-behaviour checks stay on for them, and leak checks for every other test.
    # (One variable only: gtest_discover_tests splits a list value; scripts/test.sh exports
    # OMP_WAIT_POLICY=passive for these.)
    if("derg::render" IN_LIST T_LIBS OR "derg::gui" IN_LIST T_LIBS)
      set(env "ASAN_OPTIONS=detect_leaks=0:strict_string_checks=1")
    endif()
  endif()
  # Passive OpenMP waiting: ctest runs tests side by side on 2 cores, and spinning worker
  # threads of one test would otherwise steal the cores of the other (10x slow-downs seen).
  set(props TIMEOUT ${T_TIMEOUT} ENVIRONMENT "${env}")
  if(T_LABELS)
    list(APPEND props LABELS "${T_LABELS}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

add_subdirectory(common)    # core/common
add_subdirectory(model)     # core/model
add_subdirectory(control)   # core/control
add_subdirectory(world)     # core/world
add_subdirectory(governor)  # core/governor
add_subdirectory(sim)       # core/sim
add_subdirectory(scenario)  # core/scenario
add_subdirectory(baselines) # core/baselines
add_subdirectory(dds)       # core/dds
add_subdirectory(scene)     # core/scene
add_subdirectory(teleop)    # teleop
add_subdirectory(render)    # ui/render
add_subdirectory(gui)       # ui/gui
add_subdirectory(app)       # app

# Every C++ file formatted with the project's .clang-format (cmake/CheckFormat.cmake).
find_program(DERG_CLANG_FORMAT NAMES clang-format clang-format-14)
if(DERG_CLANG_FORMAT)
  add_test(NAME format_check COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
           -DCLANG_FORMAT=${DERG_CLANG_FORMAT} -P ${PROJECT_SOURCE_DIR}/cmake/CheckFormat.cmake)
  set_tests_properties(format_check PROPERTIES TIMEOUT 120)
else()
  message(STATUS "clang-format not found: no format_check test")
endif()
