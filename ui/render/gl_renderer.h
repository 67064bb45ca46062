// OpenGL 3.3 core renderer of a scene::DrawList into the currently bound framebuffer; used by
// the GLFW window (GUI) and by the EGL offscreen path (headless), identically. It needs no window
// library: GL entry points come from libOpenGL (GLVND), whichever API made the context current.
//
// Drawing order: clear to list.background; opaque solids (instanced per mesh: sphere, capsule,
// cylinder, box, cone; drones expand to body, arms and rotors); lines and wire outlines
// (screen-space quads of the given pixel width, so widths work in a core profile); translucent
// solids back to front with depth test but no depth write; then the 2-D overlay (rects, text,
// world labels) with depth test off. GL state it changes (depth, blend, cull, program, VAO,
// buffers) is left set; the bound framebuffer and the viewport (0, 0, width, height) are not
// restored, so a GUI draws its own UI afterwards as usual.
#pragma once

#include "core/common/error.h"
#include "core/scene/camera.h"
#include "core/scene/draw_list.h"

#include <memory>
#include <string>

namespace derg::ui {

struct RenderStats {
  int draw_calls = 0;         // GL draw calls in the last render()
  int instances = 0;          // mesh instances in the last render()
  int line_segments = 0;      // line segments (including wire outlines and trails)
  int overlay_triangles = 0;  // 2-D triangles (rects and glyph quads)
};

class GlRenderer {
 public:
  GlRenderer();
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;
  // Compiles shaders and builds meshes; a GL 3.3 context must be current.
  Error init();
  // Clears and draws the list into the bound framebuffer of size width × height (pixels).
  void render(const scene::DrawList& list, const scene::Camera& cam, int width, int height);
  // Counters of the last render() (for the HUD and benchmarks).
  const RenderStats& stats() const;
  // Width × height in pixels of a text in the built-in font at `scale` (as Text2D).
  static void text_size(const std::string& text, float scale, float& w, float& h);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace derg::ui
