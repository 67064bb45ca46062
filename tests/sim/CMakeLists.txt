derg_add_test(test_sim test_simulation.cpp test_neighbor_grid.cpp TIMEOUT 300)
