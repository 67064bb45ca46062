# GUI tests: the GuiApp offscreen through EGL (no window system), and the real `derg` window
# under Xvfb.
if(TARGET derg::gui)
  derg_add_test(test_gui_headless test_gui_headless.cpp test_gui_timeline.cpp LIBS derg::gui TIMEOUT 300)
  derg_add_test(test_gui_window test_gui_window.cpp LIBS derg::gui TIMEOUT 300)
  target_compile_definitions(test_gui_window PRIVATE DERG_EXE="$<TARGET_FILE:derg>")
  add_dependencies(test_gui_window derg)
  find_library(DERG_STB_LIB stb REQUIRED)
  target_link_libraries(test_gui_window PRIVATE ${DERG_STB_LIB})
endif()
