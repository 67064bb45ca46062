# Simulation loop, channel, violations, neighbour lists; flight modes and landing (scenarios
# built through the loader).
derg_add_test(test_sim test_simulation.cpp test_channel.cpp test_flight_modes.cpp test_snapshot.cpp LIBS derg::scenario TIMEOUT 300)
derg_add_test(test_sim_stall test_stall.cpp TIMEOUT 120)
derg_add_test(test_model_gap test_model_gap.cpp TIMEOUT 300)
derg_add_test(test_broadcasts test_broadcasts.cpp TIMEOUT 300)
