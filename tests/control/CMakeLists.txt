derg_add_test(test_control test_lee_controller.cpp TIMEOUT 120)
