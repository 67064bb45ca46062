# Camera and scene-builder tests (no GL).
derg_add_test(test_scene test_camera.cpp test_scene_builder.cpp TIMEOUT 120)
