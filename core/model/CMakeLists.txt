target_sources(derg_core PRIVATE crazyflie_params.cpp quadrotor.cpp)
