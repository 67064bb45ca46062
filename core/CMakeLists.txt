# derg::core — simulation and governor. No GL, GLFW, ImGui or EGL (enforced below).
add_library(derg_core STATIC)
add_library(derg::core ALIAS derg_core)
target_include_directories(derg_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(derg_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE derg_warnings)

# The include check runs on every build, before core compiles.
add_custom_target(derg_check_core_includes
  COMMAND ${CMAKE_COMMAND} -DCORE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckCoreIncludes.cmake
  COMMENT "Checking that core/ includes no graphics headers")
add_dependencies(derg_core derg_check_core_includes)

foreach(sub common model control world governor sim scenario scene)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
