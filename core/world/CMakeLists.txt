target_sources(derg_core PRIVATE room.cpp neighbour_grid.cpp)
