target_sources(derg_core PRIVATE rng.cpp tick_clock.cpp)
