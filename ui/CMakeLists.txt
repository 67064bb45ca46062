# ui/render: OpenGL 3.3 renderer of the draw list, EGL offscreen context, PNG/ffmpeg frame output
#            (target derg::render; no GLFW, no ImGui).
# ui/gui:    GLFW window, ImGui panels, camera control and picking (target derg::gui).
foreach(sub render gui)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
