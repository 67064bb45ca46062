target_sources(derg_core PRIVATE governor.cpp)
