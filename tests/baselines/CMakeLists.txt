# The D-MPC baseline: the tracker and its QP, the priority heuristics, the comparison flights.
derg_add_test(test_baselines test_mpc_tracker.cpp test_dmpc.cpp LIBS derg::baselines TIMEOUT 120)
