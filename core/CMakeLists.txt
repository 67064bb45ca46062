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

add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(world)
add_subdirectory(governor)
add_subdirectory(sim)
add_subdirectory(scene)
# derg::scenario: a library of its own over derg::core (adds yaml-cpp).
add_subdirectory(scenario)
# derg::dds: agents as separate processes over Cyclone DDS (docs/dds.md).
add_subdirectory(dds)
# derg::baselines: the D-MPC baseline over derg::core and derg::scenario (adds NLopt).
add_subdirectory(baselines)
