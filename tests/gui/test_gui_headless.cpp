// The GUI without a window system: GuiApp draws into an EGL offscreen framebuffer, input is
// injected as teleop::InputEvents (the same path the GLFW adapter feeds). A drag pushes a
// target into a wall; the drone must stay out of it and the panels must be drawn.
#include "core/governor/governor_settings.h"
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "tests/gui/offscreen.h"
#include "ui/gui/gui_app.h"
#include "ui/gui/panel_util.h"
#include "ui/render/egl_context.h"
#include "ui/render/png_writer.h"

#include <gtest/gtest.h>
#include <imgui.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

using namespace derg;

namespace {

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

using test::kH;
using test::kW;
using test::Offscreen;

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
  ASSERT_TRUE(o.start(write_scenario("derg_gui_wall.yaml", "  - {name: cf1, position: [0.8, 0.0, 1.0]}\n"))) << o.err;
  o.app.settings().speed = 4.0;  // 4 simulated seconds per wall second: the test stays short
  o.frame({});                   // first frame frames the camera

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
  EXPECT_GT(
      count_bright(static_cast<int>(px), static_cast<int>(py), static_cast<int>(px + pw), static_cast<int>(py + ph)),
      300)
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
  EXPECT_EQ(ui::write_png(shot, kW, kH, rgb.data()).message, "");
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
  ASSERT_EQ(o.app.save_inputs(p).message, "");
  Error le;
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
  ASSERT_EQ(o.app.simulation().set_governor_config(g).message, "");
  const std::string out = (std::filesystem::temp_directory_path() / "derg_gui_saved.yaml").string();
  std::string err;
  ASSERT_EQ(o.app.save_scenario(out).message, "");
  Error le;
  const scenario::Scenario sc = scenario::load_scenario(out, le);
  ASSERT_TRUE(le.ok()) << le.str();
  const governor::GovernorConfig& h = sc.sim.governor;
  EXPECT_EQ(h.zeta_w, 0.37);
  EXPECT_EQ(h.delta_a, 0.021);
  EXPECT_EQ(h.sphere_radius, 0.2345678901234567);
  EXPECT_EQ(h.protocol, governor::Protocol::Tubes);
  EXPECT_EQ(h.kappa, g.kappa);
}

namespace {

teleop::InputEvents key_down(int key, bool press) {
  teleop::InputEvents ev;
  ev.keys_down.set(static_cast<std::size_t>(key));
  if (press) ev.presses.push_back({key, false});
  return ev;
}

}  // namespace

// Saves the GUI session's inputs to `file`, reads them back and replays them through
// run_scenario for exactly as many steps as the GUI ran; `check` gets the replayed simulation
// (then `compared` is set). `n_read` returns how many commands were read back.
void replay_through_run_path(const gui::GuiApp& app, const std::string& scen, const std::string& file,
                             const std::function<void(const sim::Simulation&)>& check, bool& compared,
                             std::size_t& n_read) {
  const auto p = (std::filesystem::temp_directory_path() / file).string();
  ASSERT_EQ(app.save_inputs(p).message, "");
  Error le;
  scenario::Scenario sc = scenario::load_scenario(scen, le);
  ASSERT_TRUE(le.ok()) << le.str();
  const sim::Simulation& gs = app.simulation();
  sc.duration = static_cast<double>(gs.step_count()) / sc.sim.control_rate;
  scenario::RunOptions ro;
  ro.inputs = scenario::read_inputs(p, gs.num_agents(), le);
  ASSERT_TRUE(le.ok()) << le.str();
  n_read = ro.inputs.size();
  ro.on_finish = [&](const sim::Simulation& rep) {
    compared = true;
    ASSERT_EQ(rep.step_count(), gs.step_count());
    check(rep);
  };
  scenario::RunSummary sum;
  ASSERT_EQ(scenario::run_scenario(sc, ro, sum).message, "");
}

// A session with target drags AND live governor changes (G key, DSM type, protocol, sliders),
// an emergency stop (X X), a take-off (hold T) and a landing (hold L), saved from the GUI and
// replayed by the headless run path (run_scenario, as `derg run --inputs`): same final state.
TEST(GuiHeadless, SessionWithGovernorChangesReplaysThroughTheRunPath) {
  Offscreen o;
  const std::string scen = write_scenario("derg_gui_session.yaml",
                                          "  - {name: a, position: [-0.6, 0.0, 1.0]}\n"
                                          "  - {name: b, position: [0.6, 0.0, 1.0]}\n");
  ASSERT_TRUE(o.start(scen)) << o.err;
  o.app.settings().speed = 2.0;
  o.frame({});
  auto idle = [&](int n) {
    for (int i = 0; i < n; ++i) o.frame(mouse(scene::Vec2(640, 790), false));
  };
  // Drag a towards b's side.
  const Vec3 a0 = o.app.simulation().states()[0].p;
  const Vec3 goal(1.0, 0.3, 1.2);
  o.frame(mouse(o.px(a0), true));
  for (int k = 1; k <= 6; ++k) o.frame(mouse(o.px(a0 + (goal - a0) * (k / 6.0)), true));
  o.frame(mouse(o.px(goal), false));
  idle(5);
  // Governor off with G, on again, then the settings the Controls panel changes.
  o.frame(key_down(teleop::kKeyG, true));
  EXPECT_FALSE(o.app.simulation().config().use_governor);
  idle(3);
  o.frame(key_down(teleop::kKeyG, true));
  EXPECT_TRUE(o.app.simulation().config().use_governor);
  governor::GovernorConfig g = o.app.simulation().config().governor;
  g.dsm = governor::DsmType::Trajectory;
  o.app.set_governor(g, true);
  idle(4);
  g.protocol = governor::Protocol::Tubes;
  o.app.set_governor(g, true);
  g.kappa = static_cast<double>(0.83f);  // a slider value (float)
  o.app.set_governor(g, true);
  idle(4);
  g.zeta_a = static_cast<double>(0.41f);
  g.sphere_radius = static_cast<double>(0.27f);
  o.app.set_governor(g, true);
  // Drag b too.
  const Vec3 b0 = o.app.simulation().states()[1].p;
  const Vec3 goal_b(-1.0, -0.4, 0.8);
  o.frame(mouse(o.px(b0), true));
  for (int k = 1; k <= 6; ++k) o.frame(mouse(o.px(b0 + (goal_b - b0) * (k / 6.0)), true));
  o.frame(mouse(o.px(goal_b), false));
  idle(6);
  // Emergency stop: X pressed twice.
  o.frame(key_down(teleop::kKeyX, true));
  o.frame({});
  o.frame(key_down(teleop::kKeyX, true));
  o.frame({});
  EXPECT_EQ(o.app.simulation().mode(0), sim::FlightMode::Disarmed);
  idle(40);  // ~1.3 s: both on the floor
  EXPECT_TRUE(o.app.simulation().states()[0].landed);
  EXPECT_EQ(o.app.simulation().record().agents[0].f_cmd, Motors::Zero());
  {
    std::vector<unsigned char> rgb(static_cast<std::size_t>(kW) * kH * 3);
    o.fb.read_rgb(rgb.data());
    const std::string shot = (std::filesystem::temp_directory_path() / "derg_gui_estop.png").string();
    EXPECT_EQ(ui::write_png(shot, kW, kH, rgb.data()).message, "");
    std::printf("screenshot: %s\n", shot.c_str());
  }
  // Release the stop (X X), take off (hold T 1 s), then land (hold L 1 s).
  o.frame(key_down(teleop::kKeyX, true));
  o.frame({});
  o.frame(key_down(teleop::kKeyX, true));
  o.frame({});
  for (int i = 0; i < 66; ++i) o.frame(key_down(teleop::kKeyT, i == 0));
  o.frame({});
  EXPECT_EQ(o.app.simulation().mode(0), sim::FlightMode::Flying);
  idle(40);
  EXPECT_FALSE(o.app.simulation().states()[0].landed);
  for (int i = 0; i < 66; ++i) o.frame(key_down(teleop::kKeyL, i == 0));
  o.frame({});
  EXPECT_EQ(o.app.simulation().mode(1), sim::FlightMode::Landing);
  idle(20);

  const sim::Simulation& gs = o.app.simulation();
  int kinds[8] = {};
  for (const auto& c : o.app.recorded_inputs()) ++kinds[static_cast<int>(c.kind)];
  EXPECT_GT(kinds[static_cast<int>(scenario::CommandKind::Target)], 10);
  EXPECT_GE(kinds[static_cast<int>(scenario::CommandKind::Governor)], 7);
  EXPECT_EQ(kinds[static_cast<int>(scenario::CommandKind::EmergencyStop)], 2);
  EXPECT_EQ(kinds[static_cast<int>(scenario::CommandKind::Arm)], 2);
  EXPECT_EQ(kinds[static_cast<int>(scenario::CommandKind::Land)], 2);

  // Save, read back and replay through run_scenario for exactly as many steps.
  bool compared = false;
  std::size_t n_read = 0;
  replay_through_run_path(
      o.app, scen, "derg_gui_session_inputs.csv",
      [&](const sim::Simulation& rep) {
        EXPECT_EQ(rep.config().use_governor, gs.config().use_governor);
        EXPECT_EQ(rep.config().governor.dsm, gs.config().governor.dsm);
        EXPECT_EQ(rep.config().governor.protocol, gs.config().governor.protocol);
        EXPECT_EQ(rep.config().governor.kappa, gs.config().governor.kappa);
        EXPECT_EQ(rep.config().governor.zeta_a, gs.config().governor.zeta_a);
        EXPECT_EQ(rep.config().governor.sphere_radius, gs.config().governor.sphere_radius);
        for (int i = 0; i < 2; ++i) {
          const auto k = static_cast<std::size_t>(i);
          EXPECT_EQ(rep.states()[k].p, gs.states()[k].p) << "agent " << i;
          EXPECT_EQ(rep.states()[k].v, gs.states()[k].v) << "agent " << i;
          EXPECT_EQ(rep.states()[k].q.coeffs(), gs.states()[k].q.coeffs()) << "agent " << i;
          EXPECT_EQ(rep.states()[k].f, gs.states()[k].f) << "agent " << i;
          EXPECT_EQ(rep.targets()[k], gs.targets()[k]) << "agent " << i;
          EXPECT_EQ(rep.mode(i), gs.mode(i)) << "agent " << i;
          EXPECT_EQ(rep.record().agents[k].v, gs.record().agents[k].v) << "agent " << i;
        }
        EXPECT_EQ(rep.violation_count(), gs.violation_count());
      },
      compared, n_read);
  ASSERT_EQ(n_read, o.app.recorded_inputs().size());
  EXPECT_TRUE(compared);
}

// The "scenario's scripted targets" box is recorded: a session that switches the script off
// (and on again later) replays through the run path to the same targets and states.
TEST(GuiHeadless, ScriptSwitchedOffAndOnReplaysThroughTheRunPath) {
  Offscreen o;
  const std::string scen = write_scenario("derg_gui_script.yaml",
                                          "  - {name: a, position: [-0.6, 0.0, 1.0]}\n"
                                          "targets:\n"
                                          "  - agent: a\n"
                                          "    waypoints:\n"
                                          "      - {t: 0.2, p: [-0.6, 1.0, 1.0]}\n"
                                          "      - {t: 0.8, p: [-0.6, -1.0, 1.0]}\n"
                                          "      - {t: 2.0, p: [0.5, -1.0, 1.2]}\n");
  ASSERT_TRUE(o.start(scen)) << o.err;
  auto run_until = [&](double t) {
    while (o.app.simulation().time() < t) o.frame({});
  };
  run_until(0.5);
  EXPECT_EQ(o.app.simulation().targets()[0], Vec3(-0.6, 1.0, 1.0));
  o.app.set_play_script(false);
  run_until(1.5);
  EXPECT_EQ(o.app.simulation().targets()[0], Vec3(-0.6, 1.0, 1.0));  // the 0.8 s waypoint skipped
  o.app.set_play_script(true);
  EXPECT_EQ(o.app.simulation().targets()[0], Vec3(-0.6, -1.0, 1.0));  // backlog at once
  run_until(2.5);
  EXPECT_EQ(o.app.simulation().targets()[0], Vec3(0.5, -1.0, 1.2));
  o.app.set_play_script(false);
  run_until(3.0);
  ASSERT_EQ(o.app.recorded_inputs().size(), 3u);

  const sim::Simulation& gs = o.app.simulation();
  bool compared = false;
  std::size_t n_read = 0;
  replay_through_run_path(
      o.app, scen, "derg_gui_script_inputs.csv",
      [&](const sim::Simulation& rep) {
        EXPECT_EQ(rep.targets()[0], gs.targets()[0]);
        EXPECT_EQ(rep.states()[0].p, gs.states()[0].p);
        EXPECT_EQ(rep.states()[0].v, gs.states()[0].v);
      },
      compared, n_read);
  EXPECT_TRUE(compared);
}

// Lesson 4: four copies in a 2 × 2 grid, one per DSM type (the invariance DSM's the fourth),
// stepped together; the same drag reaches all four; the optimally aligned, trajectory and
// invariance copies arrive sooner than the traditional one.
TEST(GuiHeadless, DsmLessonRunsFourCopiesSideBySide) {
  std::unique_ptr<ui::EglContext> ctx;
  ui::OffscreenTarget fb;
  gui::GuiApp app;
  Error e;
  ctx = ui::EglContext::create(e);
  ASSERT_TRUE(ctx) << e.message;
  ASSERT_EQ(fb.create(kW, kH, 0).message, "");
  gui::GuiOptions opt;
  opt.persist = false;
  opt.lesson = 3;
  ASSERT_EQ(app.init(opt).message, "");
  ASSERT_NE(app.dsm_compare(), nullptr);
  const gui::DsmCompare& c = *app.dsm_compare();
  constexpr int kViews = gui::DsmCompare::kViews;
  ASSERT_EQ(kViews, 4);
  for (int k = 0; k < kViews; ++k) EXPECT_EQ(static_cast<int>(c.dsm(k)), k);
  EXPECT_EQ(c.dsm(3), governor::DsmType::Invariance);
  for (int k = 0; k < kViews; ++k) EXPECT_EQ(c.sim(k).config().governor.dsm, c.dsm(k)) << "view " << k;
  EXPECT_EQ(&c.sim(0), &app.simulation());
  app.settings().speed = 4.0;
  auto frame = [&](teleop::InputEvents ev) {
    ev.dt = 1.0 / 60.0;
    fb.bind();
    app.frame(ev, kW, kH);
  };
  // The scripted 2 m jump at t = 1 s; ~6 s is enough for all four.
  int frames = 0;
  bool mid_shot = false;
  std::vector<unsigned char> rgb(static_cast<std::size_t>(kW) * kH * 3);
  while (app.simulation().time() < 6.5 && frames < 2000) {
    frame({});
    ++frames;
    if (!mid_shot && app.simulation().time() >= 2.3) {
      // Mid-jump: the traditional copy lags behind the other three.
      mid_shot = true;
      const double x0 = c.sim(0).states()[0].p.x();
      for (int k = 1; k < kViews; ++k) EXPECT_LT(x0, c.sim(k).states()[0].p.x()) << "view " << k;
      fb.read_rgb(rgb.data());
      const std::string mid = (std::filesystem::temp_directory_path() / "derg_gui_dsm_lesson_mid.png").string();
      EXPECT_EQ(ui::write_png(mid, kW, kH, rgb.data()).message, "");
      std::printf("screenshot: %s (t = %.2f s)\n", mid.c_str(), app.simulation().time());
    }
  }
  for (int k = 1; k < kViews; ++k) EXPECT_EQ(c.sim(k).step_count(), c.sim(0).step_count()) << "view " << k;
  ASSERT_TRUE(c.arrival(0)) << "traditional Lyapunov copy did not arrive";
  ASSERT_TRUE(c.arrival(1)) << "optimally aligned copy did not arrive";
  ASSERT_TRUE(c.arrival(2)) << "trajectory copy did not arrive";
  ASSERT_TRUE(c.arrival(3)) << "invariance copy did not arrive";
  std::printf("2 m jump, arrival within 5 cm: lyapunov %.3f s, optimal %.3f s, trajectory %.3f s, invariance %.3f s\n",
              *c.arrival(0), *c.arrival(1), *c.arrival(2), *c.arrival(3));
  EXPECT_LT(*c.arrival(1), 0.9 * *c.arrival(0));
  EXPECT_LT(*c.arrival(2), 0.9 * *c.arrival(0));
  EXPECT_LT(*c.arrival(3), 0.9 * *c.arrival(0));
  for (int k = 0; k < kViews; ++k) EXPECT_EQ(c.sim(k).violation_count(), 0u) << "view " << k;

  // Drag the target in the bottom-right (invariance) view: all four copies get it.
  const int vw = gui::DsmCompare::view_w(kW), vh = gui::DsmCompare::view_h(kH);
  const Vec3 r0 = app.simulation().targets()[0];
  scene::Vec2 p0;
  ASSERT_TRUE(app.camera().project(r0, vw, vh, p0));
  const double x_off = gui::DsmCompare::view_x(3, kW), y_off = gui::DsmCompare::view_y(3, kH);
  ASSERT_GT(x_off, 0.0);
  ASSERT_GT(y_off, 0.0);
  const Vec3 goal = r0 + Vec3(-0.6, 0.5, 0.0);
  scene::Vec2 p1;
  ASSERT_TRUE(app.camera().project(goal, vw, vh, p1));
  const scene::Vec2 off(x_off, y_off);
  frame(mouse(p0 + off, false));
  frame(mouse(p0 + off, true));
  for (int k = 1; k <= 8; ++k) {
    const scene::Vec2 q = p0 + (p1 - p0) * (k / 8.0);
    frame(mouse(q + off, true));
  }
  frame(mouse(p1 + off, false));
  const Vec3 r1 = app.simulation().targets()[0];
  EXPECT_GT((r1 - r0).norm(), 0.4) << "the drag in the fourth view did not move the target";
  for (int k = 1; k < kViews; ++k) EXPECT_EQ(c.sim(k).targets()[0], r1) << "view " << k;
  for (int i = 0; i < 45; ++i) frame({});

  // The picture: four views, each with its label (PNG for a look).
  fb.read_rgb(rgb.data());
  const std::string shot = (std::filesystem::temp_directory_path() / "derg_gui_dsm_lesson.png").string();
  EXPECT_EQ(ui::write_png(shot, kW, kH, rgb.data()).message, "");
  std::printf("screenshot: %s\n", shot.c_str());
  // Each cell has drawn content (not the clear colour), and the separators are light.
  // (Rows of the read-back are top-down, as the PNG.)
  for (int k = 0; k < kViews; ++k) {
    const int x0 = gui::DsmCompare::view_x(k, kW), y0 = gui::DsmCompare::view_y(k, kH);
    long n = 0;
    for (int y = y0 + vh / 5; y < y0 + vh * 4 / 5; ++y)
      for (int x = x0 + 20; x < x0 + vw - 20; ++x) {
        const unsigned char* px = &rgb[(static_cast<std::size_t>(y) * kW + x) * 3];
        if (std::abs(px[0] - 20) + std::abs(px[1] - 23) + std::abs(px[2] - 28) > 40) ++n;
      }
    EXPECT_GT(n, 1500) << "view " << k << " looks empty";
  }
  {
    // Left of the lesson window, which sits on the seam in the middle.
    const unsigned char* px = &rgb[(static_cast<std::size_t>(kH / 2) * kW + 40) * 3];
    EXPECT_GT(px[0] + px[1] + px[2], 3 * 150) << "no separator between the rows";
  }
  // Another lesson ends the comparison and gives the side panels back.
  ASSERT_EQ(app.open_lesson(0).message, "");
  EXPECT_EQ(app.dsm_compare(), nullptr);
  EXPECT_TRUE(app.settings().show_controls);
  frame({});
  app.shutdown();
}

// docs/robustness.md §5: outside the model-gap envelope (κ = 3, 50 ms motor lag, the default's
// refusal switched off with model_margin_auto: false) a zigzag of reversals every 0.4 s needs
// more than the torque reserve and tilts beyond the allowance; the status bar and the Safety panel show
// the flag (PNG for a look).
TEST(GuiHeadless, ModelGapFlagIsShownInTheStatusBarAndTheSafetyPanel) {
  const auto path = std::filesystem::temp_directory_path() / "derg_gui_model_gap.yaml";
  std::ofstream(path) << "version: 1\nname: gui-model-gap\nduration: 60\n"
                         "room: {min: [-2.0, -2.0, 0.0], max: [2.0, 2.0, 2.5]}\n"
                         "agent_radius: 0.1\nvehicle: {motor_tau: 0.05}\n"
                         "governor: {enabled: true, dsm: optimal_lyapunov, protocol: tubes, kappa: 3, "
                         "model_margin_auto: false}\n"
                         "agents:\n  - {name: cf1, position: [0.0, 0.0, 1.25]}\n"
                         "  - {name: cf2, position: [1.5, -1.5, 0.5]}\n"
                         "targets:\n  - agent: cf1\n    waypoints:\n"
                         "      - {t: 0.1, p: [1.0, -1.0, 1.25]}\n"
                         "      - {t: 0.5, p: [-1.0, 1.0, 1.25]}\n"
                         "      - {t: 0.9, p: [1.0, -1.0, 1.25]}\n"
                         "      - {t: 1.3, p: [-1.0, 1.0, 1.25]}\n"
                         "      - {t: 1.7, p: [1.0, -1.0, 1.25]}\n"
                         "      - {t: 2.1, p: [-1.0, 1.0, 1.25]}\n"
                         "      - {t: 2.5, p: [1.0, -1.0, 1.25]}\n"
                         "      - {t: 2.9, p: [-1.0, 1.0, 1.25]}\n"
                         "      - {t: 3.3, p: [1.0, -1.0, 1.25]}\n"
                         "      - {t: 3.7, p: [-1.0, 1.0, 1.25]}\n"
                         "      - {t: 4.1, p: [1.0, -1.0, 1.25]}\n"
                         "      - {t: 4.5, p: [-1.0, 1.0, 1.25]}\n";
  Offscreen o;
  ASSERT_TRUE(o.start(path.string())) << o.err;
  o.frame({});
  // Fly until cf1's flag is raised (within the first reversals), then a few frames more.
  bool raised = false;
  for (int i = 0; i < 400 && !raised; ++i) {
    o.frame({});
    const sim::StepRecord& r = o.app.simulation().record();
    raised = !r.agents.empty() && r.t - r.agents[0].inner_flag_t < 0.5;
  }
  ASSERT_TRUE(raised) << "κ = 3 with 50 ms motor lag should leave the envelope in the zigzag";
  for (int i = 0; i < 3; ++i) o.frame({});
  const sim::StepRecord& r = o.app.simulation().record();
  EXPECT_LT(r.t - r.agents[0].inner_flag_t, 1.0) << "the flag should still be on screen";
  EXPECT_GT(r.t - r.agents[1].inner_flag_t, 1.0) << "the hovering drone never left the envelope";

  std::vector<unsigned char> rgb(static_cast<std::size_t>(kW) * kH * 3);
  o.fb.read_rgb(rgb.data());
  // The flag's colour (1.0, 0.4, 0.3) inside a panel's rectangle (read_rgb's rows run top-down).
  auto flag_pixels = [&](const char* panel) {
    float px, py, pw, ph;
    if (!o.app.panel_rect(panel, px, py, pw, ph)) return -1L;
    long n = 0;
    for (int y = std::max(0, static_cast<int>(py)); y < std::min(kH, static_cast<int>(py + ph)); ++y)
      for (int x = std::max(0, static_cast<int>(px)); x < std::min(kW, static_cast<int>(px + pw)); ++x) {
        const unsigned char* c = &rgb[(static_cast<std::size_t>(y) * kW + x) * 3];
        if (c[0] > 190 && c[1] > 60 && c[1] < 140 && c[2] > 40 && c[2] < 120) ++n;
      }
    return n;
  };
  const long status = flag_pixels("##status"), safety = flag_pixels("Safety margins");
  std::printf("model-gap flag pixels: status bar %ld, Safety panel %ld\n", status, safety);
  EXPECT_GT(status, 20) << "no \"model gap\" text in the status bar";
  EXPECT_GT(safety, 20) << "no model-gap warning in the Safety panel";
  const std::string shot = (std::filesystem::temp_directory_path() / "derg_gui_model_gap.png").string();
  EXPECT_EQ(ui::write_png(shot, kW, kH, rgb.data()).message, "");
  std::printf("screenshot: %s\n", shot.c_str());
}

// People and hand-flown drones in the GUI (docs/theory.md §15): a press on a person's body and a
// drag send it walking to where the cursor put it (recorded as `mover` commands; no drone's
// target moves), and a drone taken by hand is drawn as one and recorded as a `hand` command.
TEST(GuiHeadless, DraggingAPersonSendsItWalkingAndADroneIsTakenByHand) {
  Offscreen o;
  ASSERT_TRUE(o.start(write_scenario("derg_gui_person.yaml",
                                     "  - {name: cf1, position: [0.8, 0.8, 1.0]}\n"
                                     "  - {name: cf2, position: [-0.8, 0.8, 1.0]}\n"
                                     "movers:\n"
                                     "  - {name: walker, max_speed: 1.0, path: [{t: 0, at: [0.0, -1.0]}]}\n")))
      << o.err;
  o.app.settings().speed = 4.0;
  o.frame({});
  const std::vector<Vec3> targets0 = o.app.simulation().targets();
  // Grab the person at chest height and move the grabbed point 1.2 m to +x.
  const Vec3 grab(0.0, -1.0, 1.0), to(1.2, -1.0, 1.0);
  o.frame(mouse(o.px(grab), false));
  EXPECT_EQ(o.app.mover_drag().hover(), 0) << "the person is not under the cursor";
  o.frame(mouse(o.px(grab), true));
  EXPECT_TRUE(o.app.mover_drag().holding());
  for (int k = 1; k <= 10; ++k) o.frame(mouse(o.px(grab + (to - grab) * (k / 10.0)), true));
  ASSERT_EQ(o.app.screenshot((std::filesystem::temp_directory_path() / "derg_gui_person_drag.png").string()).message,
            "");
  o.frame(mouse(o.px(to), false));
  EXPECT_FALSE(o.app.mover_drag().holding());
  const auto& rec = o.app.recorded_inputs();
  ASSERT_FALSE(rec.empty());
  int movers = 0;
  for (const scenario::TargetCommand& c : rec) {
    EXPECT_EQ(c.kind, scenario::CommandKind::Mover) << "a drone command came out of a person drag";
    movers += c.kind == scenario::CommandKind::Mover;
  }
  EXPECT_GE(movers, 3);
  // The grabbed point of the body (where the press ray enters it) followed the cursor on its
  // horizontal plane: the goal is where the last ray meets that plane, plus centre − grab point.
  Vec3 o0, d0, o1, d1;
  const scene::Vec2 p0 = o.px(grab), p1 = o.px(to);
  o.app.camera().ray(p0.x(), p0.y(), kW, kH, o0, d0);
  o.app.camera().ray(p1.x(), p1.y(), kW, kH, o1, d1);
  const double t0 = teleop::ray_mover(o0, d0, teleop::MoverBody{0.0, -1.0, 0.25, 1.8}, 0.0);
  ASSERT_GT(t0, 0.0);
  const Vec3 hit0 = o0 + t0 * d0;
  const Vec3 hit1 = o1 + ((hit0.z() - o1.z()) / d1.z()) * d1;
  const Vec3 want = hit1 + Vec3(0.0 - hit0.x(), -1.0 - hit0.y(), 0.0);
  EXPECT_NEAR(rec.back().r.x(), want.x(), 1e-9);
  EXPECT_NEAR(rec.back().r.y(), want.y(), 1e-9);
  EXPECT_NEAR(want.x(), 1.2, 0.1);  // and that is about where the cursor was taken
  EXPECT_NEAR(want.y(), -1.0, 0.1);
  EXPECT_EQ(o.app.simulation().targets(), targets0) << "the press reached a drone";
  // Take cf1 by hand (what the Controls panel's checkbox sends) and let the person walk.
  ASSERT_TRUE(o.app.command(scenario::hand_command(0.0, 0, true)));
  EXPECT_TRUE(o.app.simulation().hand_flown(0));
  EXPECT_EQ(o.app.recorded_inputs().back().kind, scenario::CommandKind::Hand);
  for (int i = 0; i < 40; ++i) o.frame(mouse(scene::Vec2(640, 790), false));
  const sim::StepRecord& r = o.app.simulation().record();
  ASSERT_EQ(r.movers.size(), 2u);                  // the person and the hand-flown drone
  EXPECT_NEAR(r.movers[0].p.x(), want.x(), 1e-9);  // it walked there
  EXPECT_NEAR(r.movers[0].p.y(), want.y(), 1e-9);
  EXPECT_EQ(r.movers[1].agent, 0);
  EXPECT_EQ(o.app.simulation().violation_count(), 0u);
  ASSERT_EQ(o.app.screenshot((std::filesystem::temp_directory_path() / "derg_gui_person_hand.png").string()).message,
            "");
}

// With the invariance DSM the phase-plane inset draws the active term's invariant polygon
// (docs/theory.md §3.4): the data the panel draws is non-empty for the selected, moving drone.
TEST(GuiHeadless, InvarianceDsmPhasePlaneDrawsThePolygon) {
  const auto p = std::filesystem::temp_directory_path() / "derg_gui_invariance.yaml";
  std::ofstream(p) << "version: 1\nname: gui-invariance\nduration: 60\n"
                      "room: {min: [-2.0, -2.0, 0.0], max: [2.0, 2.0, 2.5]}\n"
                      "governor: {dsm: invariance, protocol: tubes}\n"
                      "agents:\n  - {name: cf1, position: [-1.2, 0.0, 1.0]}\n"
                      "targets:\n  - {agent: cf1, waypoints: [{t: 0.2, p: [1.2, 0.0, 1.0]}]}\n";
  Offscreen o;
  ASSERT_TRUE(o.start(p.string())) << o.err;
  o.app.select({0});
  o.app.settings().speed = 1.0;
  for (int i = 0; i < 40 && o.app.simulation().time() < 0.6; ++i) o.frame({});
  o.app.set_paused(true);
  o.frame({});
  const sim::Simulation& s = o.app.shown();
  const governor::PhasePlane ph = governor::phase_plane(s.governor_model(), s.record().agents[0].gov);
  EXPECT_GE(ph.term, 0);
  EXPECT_FALSE(ph.polygon.empty()) << "term " << ph.term;
  ASSERT_EQ(o.app.screenshot((std::filesystem::temp_directory_path() / "derg_gui_invariance.png").string()).message,
            "");
}

// The GUI's font has ASCII and Latin-1 only: Greek letters and the other symbols of the settings'
// descriptors and refusal messages are spelled out, Latin-1 is kept, anything else is '?'.
TEST(PanelText, SymbolsBeyondTheFontAreSpelledOut) {
  using gui::panels::font_safe;
  EXPECT_EQ(font_safe("κ·ρ_max ≤ 2.25 m/s, μ_p ≈ 0.2 m (§5)"), "kappa·rho_max <= 2.25 m/s, mu_p ~ 0.2 m (§5)");
  EXPECT_EQ(font_safe("Δ − Γ, S⊥, m/s², ‖e‖"), "Delta - Gamma, Sperp, m/s², |e|");
  EXPECT_EQ(font_safe("plain ASCII"), "plain ASCII");
  EXPECT_EQ(font_safe("\xE2\x98\x83"), "?");     // a snowman: not in the font, not named
  EXPECT_EQ(font_safe("cut \xCE"), "cut \xCE");  // a truncated sequence passes as one byte
  // Every setting's tooltip text comes out in the font's range.
  for (const governor::Setting& st : governor::kSettings) {
    const std::string t = font_safe(std::string(st.meaning) + st.unit + governor::valid_text(st));
    for (std::size_t i = 0; i < t.size(); ++i) {
      const auto b = static_cast<unsigned char>(t[i]);
      if (b < 0x80) continue;
      ASSERT_TRUE(b == 0xC2 || b == 0xC3) << st.name << ": " << t;  // a Latin-1 code point's lead byte
      ++i;
    }
  }
}
