derg_add_test(test_model test_quadrotor.cpp test_hexrotor.cpp TIMEOUT 120)
