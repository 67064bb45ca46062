target_sources(derg_core PRIVATE room.cpp neighbor_grid.cpp)
