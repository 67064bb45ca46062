target_sources(derg_core PRIVATE
  governor.cpp
  conditions.cpp
  nav_field.cpp
  dsm_lyapunov.cpp
  dsm_invariance.cpp
  optimal_p.cpp
  dsm_trajectory.cpp
  tube_geometry.cpp
  error_margin.cpp)
# NLopt: the offline NLP of the invariance DSM (docs/theory.md §3.4).
target_link_libraries(derg_core PRIVATE PkgConfig::NLOPT_CXX)
