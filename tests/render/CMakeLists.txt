# Headless image tests of the GL renderer through EGL + Mesa (llvmpipe): they FAIL, naming the
# reason, when EGL cannot initialise.
if(TARGET derg::render)
  derg_add_test(test_render_image test_render_image.cpp test_video_pipe.cpp LIBS derg::render TIMEOUT 300)
endif()
# The CPU chart rasteriser (no GL needed).
if(TARGET derg::render)
  derg_add_test(test_chart test_chart.cpp LIBS derg::render TIMEOUT 60)
endif()
