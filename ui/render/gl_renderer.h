// OpenGL 3.3 core renderer of a scene::DrawList into the currently bound framebuffer; used by
// the GLFW window (GUI) and by the EGL offscreen path (headless), identically.
#pragma once

#include "core/scene/camera.h"
#include "core/scene/draw_list.h"

#include <memory>
#include <string>

namespace derg::ui {

class GlRenderer {
 public:
  GlRenderer();
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;
  // Compiles shaders and builds meshes; a GL 3.3 context must be current. false + message on error.
  bool init(std::string& error);
  // Clears and draws the list into the bound framebuffer of size width × height (pixels).
  void render(const scene::DrawList& list, const scene::Camera& cam, int width, int height);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace derg::ui
