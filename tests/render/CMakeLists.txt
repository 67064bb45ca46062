# Camera and scene-builder tests (no GL), and headless image tests of the GL renderer through
# EGL + Mesa (llvmpipe): they FAIL, naming the reason, when EGL cannot initialise.
derg_add_test(test_scene test_camera.cpp test_scene_builder.cpp TIMEOUT 120)
if(TARGET derg::render)
  derg_add_test(test_render_image test_render_image.cpp test_video_pipe.cpp LIBS derg::render TIMEOUT 300)
endif()
