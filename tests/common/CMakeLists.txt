derg_add_test(test_common test_tick_clock.cpp TIMEOUT 60)
