# ui/render: OpenGL 3.3 renderer of the draw list, EGL offscreen context, PNG/ffmpeg frame output
#            (target derg::render; no GLFW, no ImGui).
# ui/gui:    GLFW window, ImGui panels, camera control and picking (target derg::gui).
add_subdirectory(render)
add_subdirectory(gui)
