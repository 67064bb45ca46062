# GUI tests: the GuiApp offscreen through EGL (no window system), and the real `derg` window
# under Xvfb.
if(TARGET derg::gui)
  derg_add_test(test_gui_headless test_gui_headless.cpp test_gui_timeline.cpp LIBS derg::gui TIMEOUT 300)
  derg_add_test(test_gui_window test_gui_window.cpp LIBS derg::gui TIMEOUT 300)
  # The lessons: each opens and draws; the crowd and margin lessons' quoted numbers, flown.
  derg_add_test(test_gui_lessons test_gui_lessons.cpp LIBS derg::gui TIMEOUT 300)
  target_compile_definitions(test_gui_window PRIVATE DERG_EXE="$<TARGET_FILE:derg>")
  add_dependencies(test_gui_window derg)
  find_library(DERG_STB_LIB stb REQUIRED)
  target_link_libraries(test_gui_window PRIVATE ${DERG_STB_LIB})
  # derg gui --dds rendered: ViewerApp offscreen against a free-running swarm of agent processes
  # (domain 74, loopback), which the test stops; runs alone like the other DDS tests.
  derg_add_test(test_gui_viewer test_gui_viewer.cpp LIBS derg::gui derg::dds TIMEOUT 180)
  target_compile_definitions(test_gui_viewer PRIVATE DERG_EXE="$<TARGET_FILE:derg>")
  add_dependencies(test_gui_viewer derg)
endif()
