# Simulation loop, channel, violations, neighbour lists; flight modes and landing (scenarios
# built through the loader).
derg_add_test(test_sim test_simulation.cpp test_flight_modes.cpp LIBS derg::scenario TIMEOUT 300)
