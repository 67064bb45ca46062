target_sources(derg_core PRIVATE error.cpp rng.cpp tick_clock.cpp)
