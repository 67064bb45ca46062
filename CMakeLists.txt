# derg: Distributed Explicit Reference Governor for a Crazyflie swarm in a confined room.
cmake_minimum_required(VERSION 3.25)
project(derg VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DERG_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DERG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DERG_BUILD_BENCH "Build the Google Benchmark programs (not run by ctest)" ON)
option(DERG_BUILD_GUI "Build the GL renderer, the EGL headless path and the GLFW/ImGui app" ON)

if(DERG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for our own code (targets add them through derg_warnings).
add_library(derg_warnings INTERFACE)
target_compile_options(derg_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(yaml-cpp REQUIRED)
# Debian's yaml-cpp 0.7 exports a plain `yaml-cpp` target; give it the namespaced name.
if(NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp ALIAS yaml-cpp)
endif()
find_package(Threads REQUIRED)
# NLopt's C++ library (Debian libnlopt-cxx-dev) for the offline NLP of the invariance DSM
# (docs/theory.md §3.4), through pkg-config: its CMake package shares the name NLopt with the C
# library's, which CMake may find first.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT_CXX REQUIRED IMPORTED_TARGET nlopt_cxx)
# Cyclone DDS (C API and idlc_generate) for derg agent and derg swarm (docs/dds.md).
find_package(CycloneDDS REQUIRED CONFIG)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

add_subdirectory(core)
if(DERG_BUILD_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(teleop)
add_subdirectory(app)

if(DERG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(DERG_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
