derg_add_test(test_model test_quadrotor.cpp TIMEOUT 120)
