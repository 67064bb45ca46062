target_sources(derg_core PRIVATE simulation.cpp sim_config.cpp channel.cpp neighbour_list.cpp flight_modes.cpp
                                 snapshot.cpp model_gap.cpp movers.cpp)
