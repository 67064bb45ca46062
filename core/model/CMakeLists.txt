target_sources(derg_core PRIVATE vehicle_params.cpp quadrotor.cpp hexrotor.cpp)
