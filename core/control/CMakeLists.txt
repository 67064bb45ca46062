target_sources(derg_core PRIVATE lee_controller.cpp hex_controller.cpp)
