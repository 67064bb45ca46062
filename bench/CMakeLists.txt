# Google Benchmark programs: built by default, not run by ctest.
file(GLOB DERG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS DERG_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE derg::core benchmark::benchmark derg_warnings)
endforeach()
