derg_add_test(test_model test_quadrotor.cpp test_controller.cpp TIMEOUT 120)
