target_sources(derg_core PRIVATE
  governor.cpp
  conditions.cpp
  nav_field.cpp
  dsm_lyapunov.cpp
  optimal_p.cpp
  dsm_trajectory.cpp
  tube_geometry.cpp
  error_margin.cpp)
