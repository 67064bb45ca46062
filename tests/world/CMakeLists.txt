derg_add_test(test_world test_neighbour_grid.cpp TIMEOUT 120)
