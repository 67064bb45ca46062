// GuiApp in an EGL offscreen framebuffer for the GUI tests: start() builds the context, the
// framebuffer and the app on a scenario; frame() draws one frame from injected input events.
#pragma once

#include "ui/gui/gui_app.h"
#include "ui/render/egl_context.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace derg::test {

inline constexpr int kW = 1280, kH = 800;

struct Offscreen {
  std::unique_ptr<ui::EglContext> ctx;
  ui::OffscreenTarget fb;
  gui::GuiApp app;
  std::string err;
  bool start(const std::string& scenario) {
    Error e;
    ctx = ui::EglContext::create(e);
    if (!e) e = fb.create(kW, kH, 0);
    err = e.message;
    if (e) return false;
    gui::GuiOptions o;
    o.persist = false;
    o.scenario = scenario;
    e = app.init(o);
    err = e.message;
    return !e;
  }
  gui::FrameResult frame(teleop::InputEvents ev) {
    ev.dt = 1.0 / 60.0;
    fb.bind();
    return app.frame(ev, kW, kH);
  }
  scene::Vec2 px(const Vec3& x) {
    scene::Vec2 p(-1, -1);
    EXPECT_TRUE(app.camera().project(x, kW, kH, p));
    return p;
  }
};

}  // namespace derg::test
