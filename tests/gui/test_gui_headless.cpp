// The GUI without a window system: GuiApp draws into an EGL offscreen framebuffer, input is
// injected as teleop::InputEvents (the same path the GLFW adapter feeds). A drag pushes a
// target into a wall; the drone must stay out of it and the panels must be drawn.
#include "ui/gui/gui_app.h"
#include "ui/render/egl_context.h"
#include "core/scenario/loader.h"
#include "ui/render/png_writer.h"

#include <gtest/gtest.h>
#include <imgui.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace derg;

namespace {

constexpr int kW = 1280, kH = 800;

std::string write_scenario(const std::string& name, const std::string& agents) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << "version: 1\nname: gui-test\nduration: 60\n"
                      "room: {min: [-2.0, -2.0, 0.0], max: [2.0, 2.0, 2.5]}\n"
                      "agent_radius: 0.1\n"
                      "governor: {enabled: true, dsm: lyapunov, protocol: spheres, kappa: 1.5}\n"
                      "agents:\n"
                   << agents;
  return p.string();
}

struct Offscreen {
  std::unique_ptr<ui::EglContext> ctx;
  ui::OffscreenTarget fb;
  gui::GuiApp app;
  std::string err;
  bool start(const std::string& scenario) {
    ctx = ui::EglContext::create(err);
    if (!ctx) return false;
    if (!fb.create(kW, kH, 0, err)) return false;
    gui::GuiOptions o;
    o.persist = false;
    o.scenario = scenario;
    return app.init(o, err);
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

teleop::InputEvents mouse(const scene::Vec2& p, bool down) {
  teleop::InputEvents ev;
  ev.mouse_x = p.x();
  ev.mouse_y = p.y();
  ev.mouse_down[teleop::kMouseLeft] = down;
  return ev;
}

}  // namespace

TEST(GuiHeadless, DragIntoAWallKeepsTheDroneOutAndDrawsThePanels) {
  Offscreen o;
  ASSERT_TRUE(o.start(write_scenario("derg_gui_wall.yaml", "  - {name: cf1, position: [0.8, 0.0, 1.0]}\n")))
      << o.err;
  o.app.settings().speed = 4.0;  // 4 simulated seconds per wall second: the test stays short
  o.frame({});                  // first frame frames the camera

  // Press on the drone and drag its target 1 m into the +x wall (room max x = 2 m).
  const Vec3 start = o.app.simulation().states()[0].p;
  const Vec3 goal(3.0, 0.0, start.z());
  o.frame(mouse(o.px(start), false));
  o.frame(mouse(o.px(start), true));
  for (int k = 1; k <= 12; ++k) o.frame(mouse(o.px(start + (goal - start) * (k / 12.0)), true));
  o.frame(mouse(o.px(goal), false));
  const Vec3 r = o.app.simulation().targets()[0];
  EXPECT_GT(r.x(), 2.5) << "the drag did not move the target into the wall";
  EXPECT_NEAR(r.z(), start.z(), 1e-6) << "a plain drag keeps the altitude";
  ASSERT_FALSE(o.app.recorded_inputs().empty());
  EXPECT_EQ(o.app.recorded_inputs().back().r, r);  // recorded exactly as set

  // Let it fly for ~5 s of simulated time.
  for (int i = 0; i < 75; ++i) o.frame(mouse(scene::Vec2(640, 790), false));
  const auto& sim = o.app.simulation();
  EXPECT_GT(sim.time(), 4.0);
  EXPECT_EQ(sim.violation_count(), 0u);
  EXPECT_EQ(o.app.violations_seen(), 0u);
  EXPECT_GE(o.app.min_clearance_seen(), 0.0);
  const double x = sim.states()[0].p.x();
  EXPECT_GT(x, 1.3) << "the governor should let the drone approach the wall";
  EXPECT_LT(x, 2.0 - sim.config().agent_radius) << "the drone touched the wall";

  // ImGui drew the panels: vertices, and text pixels inside the Controls window.
  const ImDrawData* dd = o.app.draw_data();
  ASSERT_NE(dd, nullptr);
  EXPECT_GE(dd->CmdListsCount, 4);
  EXPECT_GT(dd->TotalVtxCount, 2000);
  float px, py, pw, ph;
  ASSERT_TRUE(o.app.panel_rect("Controls", px, py, pw, ph));
  std::vector<unsigned char> rgb(static_cast<std::size_t>(kW) * kH * 3);
  o.fb.read_rgb(rgb.data());
  auto count_bright = [&](int x0, int y0, int x1, int y1) {
    long n = 0;
    for (int y = std::max(0, y0); y < std::min(kH, y1); ++y)
      for (int xx = std::max(0, x0); xx < std::min(kW, x1); ++xx) {
        const unsigned char* c = &rgb[(static_cast<std::size_t>(y) * kW + xx) * 3];
        if (c[0] > 180 && c[1] > 180 && c[2] > 180) ++n;
      }
    return n;
  };
  EXPECT_GT(count_bright(static_cast<int>(px), static_cast<int>(py), static_cast<int>(px + pw), static_cast<int>(py + ph)), 300)
      << "no text in the Controls panel";
  // The 3-D room: the middle of the image differs from the clear colour.
  long room = 0;
  for (int y = 200; y < 600; ++y)
    for (int xx = 340; xx < 880; ++xx) {
      const unsigned char* c = &rgb[(static_cast<std::size_t>(y) * kW + xx) * 3];
      if (std::abs(c[0] - 20) + std::abs(c[1] - 23) + std::abs(c[2] - 28) > 40) ++room;
    }
  EXPECT_GT(room, 5000) << "the room was not drawn";

  const std::string shot = (std::filesystem::temp_directory_path() / "derg_gui_headless.png").string();
  std::string err;
  EXPECT_TRUE(ui::write_png(shot, kW, kH, rgb.data(), err)) << err;
  std::printf("screenshot: %s\n", shot.c_str());
}

TEST(GuiHeadless, KeysPauseStepAndToggleTheGovernor) {
  Offscreen o;
  ASSERT_TRUE(o.start(write_scenario("derg_gui_keys.yaml",
                                     "  - {name: a, position: [-1.0, 0.0, 1.0]}\n"
                                     "  - {name: b, position: [1.0, 0.0, 1.0]}\n")))
      << o.err;
  o.frame({});
  teleop::InputEvents ev;
  ev.presses.push_back({teleop::kKeySpace, false});
  o.frame(ev);
  EXPECT_TRUE(o.app.paused());
  const auto n0 = o.app.simulation().step_count();
  o.frame({});
  EXPECT_EQ(o.app.simulation().step_count(), n0);  // paused: no steps
  teleop::InputEvents step;
  step.presses.push_back({teleop::kKeyRight, false});
  o.frame(step);
  EXPECT_EQ(o.app.simulation().step_count(), n0 + 1);  // one single step
  teleop::InputEvents g;
  g.presses.push_back({teleop::kKeyG, false});
  o.frame(g);
  EXPECT_FALSE(o.app.simulation().config().use_governor);
  teleop::InputEvents plus;
  plus.presses.push_back({teleop::kKeyEqual, false});
  o.frame(plus);
  EXPECT_DOUBLE_EQ(o.app.speed(), 2.0);
  // Tab selects the next drone; W moves its target forward (camera-relative, horizontal).
  teleop::InputEvents tab;
  tab.presses.push_back({teleop::kKeyTab, false});
  o.frame(tab);
  ASSERT_EQ(o.app.selection(), std::vector<int>{1});
  const Vec3 r0 = o.app.simulation().targets()[1];
  teleop::InputEvents w;
  w.keys_down.set(teleop::kKeyW);
  for (int i = 0; i < 30; ++i) o.frame(w);  // 0.5 s at 0.5 m/s
  const Vec3 d = o.app.simulation().targets()[1] - r0;
  EXPECT_NEAR(d.norm(), 0.25, 0.01);
  EXPECT_NEAR(d.z(), 0.0, 1e-12);
  // Inputs recorded with the sim time replay through the scenario's input format.
  const auto p = (std::filesystem::temp_directory_path() / "derg_gui_inputs.csv").string();
  std::string err;
  ASSERT_TRUE(o.app.save_inputs(p, err)) << err;
  scenario::LoadError le;
  const auto back = scenario::read_inputs(p, 2, le);
  ASSERT_TRUE(le.ok()) << le.str();
  ASSERT_EQ(back.size(), o.app.recorded_inputs().size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].t, o.app.recorded_inputs()[i].t);
    EXPECT_EQ(back[i].r, o.app.recorded_inputs()[i].r);
  }
}

TEST(GuiHeadless, RecordedInputsReplayBitIdentically) {
  Offscreen o;
  ASSERT_TRUE(o.start(write_scenario("derg_gui_replay.yaml",
                                     "  - {name: a, position: [-0.5, 0.0, 1.0]}\n"
                                     "  - {name: b, position: [0.5, 0.0, 1.0]}\n")))
      << o.err;
  o.app.settings().speed = 2.0;
  o.frame({});
  // Drag drone a through drone b, then steer b with the keyboard.
  const Vec3 a0 = o.app.simulation().states()[0].p;
  const Vec3 goal(1.5, 0.2, 1.2);
  o.frame(mouse(o.px(a0), true));
  for (int k = 1; k <= 8; ++k) o.frame(mouse(o.px(a0 + (goal - a0) * (k / 8.0)), true));
  o.frame(mouse(o.px(goal), false));
  o.app.select({1});
  teleop::InputEvents d;
  d.keys_down.set(teleop::kKeyA);
  for (int i = 0; i < 20; ++i) o.frame(d);
  for (int i = 0; i < 20; ++i) o.frame({});
  const auto& gs = o.app.simulation();
  ASSERT_GT(gs.step_count(), 100u);
  ASSERT_GT(o.app.recorded_inputs().size(), 5u);

  // Replay as the headless runner does: before each step the due script commands, then the
  // due recorded inputs (core/scenario/inputs.h CommandQueue).
  sim::Simulation rep(o.app.scenario().sim);
  scenario::CommandQueue script(o.app.scenario().script), inputs(o.app.recorded_inputs());
  while (rep.step_count() < gs.step_count()) {
    script.apply_due(rep);
    inputs.apply_due(rep);
    rep.step();
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(rep.states()[static_cast<std::size_t>(i)].p, gs.states()[static_cast<std::size_t>(i)].p) << "agent " << i;
    EXPECT_EQ(rep.states()[static_cast<std::size_t>(i)].v, gs.states()[static_cast<std::size_t>(i)].v) << "agent " << i;
    EXPECT_EQ(rep.targets()[static_cast<std::size_t>(i)], gs.targets()[static_cast<std::size_t>(i)]) << "agent " << i;
  }
}

// Saving a scenario from the GUI keeps every governor setting chosen there (sliders included).
TEST(GuiHeadless, SavedScenarioKeepsEveryGovernorSetting) {
  Offscreen o;
  ASSERT_TRUE(o.start(write_scenario("derg_gui_save.yaml", "  - {position: [0.0, 0.0, 1.0]}\n"))) << o.err;
  governor::GovernorConfig g = o.app.simulation().config().governor;
  g.zeta_w = 0.37;
  g.delta_a = 0.021;
  g.sphere_radius = 0.2345678901234567;
  g.protocol = governor::Protocol::Tubes;
  ASSERT_EQ(o.app.simulation().set_governor_config(g), "");
  const std::string out = (std::filesystem::temp_directory_path() / "derg_gui_saved.yaml").string();
  std::string err;
  ASSERT_TRUE(o.app.save_scenario(out, err)) << err;
  scenario::LoadError le;
  const scenario::Scenario sc = scenario::load_scenario(out, le);
  ASSERT_TRUE(le.ok()) << le.str();
  const governor::GovernorConfig& h = sc.sim.governor;
  EXPECT_EQ(h.zeta_w, 0.37);
  EXPECT_EQ(h.delta_a, 0.021);
  EXPECT_EQ(h.sphere_radius, 0.2345678901234567);
  EXPECT_EQ(h.protocol, governor::Protocol::Tubes);
  EXPECT_EQ(h.kappa, g.kappa);
}
