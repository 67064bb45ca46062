# derg::render — OpenGL 3.3 renderer of scene::DrawList, EGL offscreen context, PNG and ffmpeg
# frame output. No GLFW, no ImGui: the GUI links this and draws into its own window.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
# stb (Debian libstb-dev): stb_image_write is compiled into libstb, stb_easy_font is header-only.
find_path(DERG_STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_library(DERG_STB_LIBRARY stb REQUIRED)

add_library(derg_render STATIC
  gl_renderer.cpp
  egl_context.cpp
  png_writer.cpp
  chart.cpp
  frame_output.cpp
  video_pipe.cpp)
add_library(derg::render ALIAS derg_render)
target_include_directories(derg_render PRIVATE ${DERG_STB_INCLUDE_DIR})
target_compile_definitions(derg_render PRIVATE GL_GLEXT_PROTOTYPES=1)
target_link_libraries(derg_render PUBLIC derg::core OpenGL::GL OpenGL::EGL
                      PRIVATE ${DERG_STB_LIBRARY} derg_warnings)
