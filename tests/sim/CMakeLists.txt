derg_add_test(test_sim test_simulation.cpp test_channel.cpp test_neighbor_grid.cpp test_tick_clock.cpp TIMEOUT 300)
