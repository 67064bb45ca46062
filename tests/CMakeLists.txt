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
  # Passive OpenMP waiting: ctest runs tests side by side on 2 cores, and spinning worker
  # threads of one test would otherwise steal the cores of the other (10x slow-downs seen).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}" ENVIRONMENT "OMP_WAIT_POLICY=passive")
endfunction()

file(GLOB subdirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d IN LISTS subdirs)
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
