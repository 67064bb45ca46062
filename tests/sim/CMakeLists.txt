derg_add_test(test_sim test_simulation.cpp test_neighbor_grid.cpp test_tick_clock.cpp TIMEOUT 300)
derg_add_test(test_sim_stall test_stall.cpp TIMEOUT 120)
