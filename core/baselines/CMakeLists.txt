# derg::baselines — the D-MPC baseline (docs/theory.md §8.2) and the D-ERG vs D-MPC flights
# (§8.3). Its QPs are solved with NLopt's SLSQP (Debian libnlopt-cxx-dev, which brings
# libnlopt-dev). Debian ships two CMake configs for the package name NLopt: cmake/nlopt (target
# NLopt::nlopt, the C library used here) and cmake/nlopt_cxx (NLopt::nlopt_cxx); either serves.
if(NOT TARGET NLopt::nlopt AND NOT TARGET NLopt::nlopt_cxx)
  find_package(NLopt CONFIG REQUIRED)
endif()
if(TARGET NLopt::nlopt)
  set(DERG_NLOPT_TARGET NLopt::nlopt)
else()
  set(DERG_NLOPT_TARGET NLopt::nlopt_cxx)
endif()
add_library(derg_baselines STATIC mpc_tracker.cpp dmpc.cpp compare.cpp)
add_library(derg::baselines ALIAS derg_baselines)
target_link_libraries(derg_baselines PUBLIC derg::core derg::scenario PRIVATE ${DERG_NLOPT_TARGET} derg_warnings)
