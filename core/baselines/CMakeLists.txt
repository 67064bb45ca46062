# derg::baselines — the D-MPC baseline (docs/theory.md §8.2) and the D-ERG vs D-MPC flights
# (§8.3). Its QPs are solved with NLopt's SLSQP through its C API, linked from the C++ library
# found once in the top-level CMakeLists.txt (PkgConfig::NLOPT_CXX, which exports the C API too).
add_library(derg_baselines STATIC mpc_tracker.cpp dmpc.cpp compare.cpp)
add_library(derg::baselines ALIAS derg_baselines)
target_link_libraries(derg_baselines PUBLIC derg::core derg::scenario PRIVATE PkgConfig::NLOPT_CXX derg_warnings)
