# Teleop maths: guarded buttons, gamepad and keyboard mapping, picking, mouse drag, event scripts.
derg_add_test(test_teleop test_teleop.cpp LIBS derg::teleop TIMEOUT 60)
