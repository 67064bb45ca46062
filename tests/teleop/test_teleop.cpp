// Teleop without any window: guarded buttons, gamepad mapping files, picking, dragging,
// box selection, keyboard intent and event scripts.
#include "teleop/event_script.h"
#include "teleop/gamepad_mapping.h"
#include "teleop/guarded_button.h"
#include "teleop/mouse_teleop.h"
#include "teleop/mover_drag.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace derg;
using namespace derg::teleop;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

// [SECTION] guarded buttons

TEST(GuardedButton, HoldFiresOnceAfterTheHoldTime) {
  GuardedButton b({Guard::Hold, 1.0, 0.5});
  int fired = 0;
  for (int i = 0; i < 45; ++i) fired += b.update(true, 0.02);  // 0.88 s held
  EXPECT_EQ(fired, 0);
  EXPECT_GT(b.progress(), 0.8);
  for (int i = 0; i < 100; ++i) fired += b.update(true, 0.02);  // keeps holding
  EXPECT_EQ(fired, 1);
  fired += b.update(false, 0.02);
  for (int i = 0; i < 30; ++i) fired += b.update(true, 0.02);  // a short second press
  EXPECT_EQ(fired, 1);
}

TEST(GuardedButton, DoublePressNeedsTwoPressesInsideTheWindow) {
  GuardedButton b({Guard::DoublePress, 1.0, 0.5});
  auto press = [&](double gap) {
    bool f = false;
    for (double t = 0; t < gap; t += 0.02) f |= b.update(false, 0.02);
    f |= b.update(true, 0.02);
    f |= b.update(true, 0.02);
    return f;
  };
  EXPECT_FALSE(press(0.1));  // first press arms it
  EXPECT_TRUE(b.armed());
  EXPECT_TRUE(press(0.2));   // second within 0.5 s fires
  EXPECT_FALSE(press(0.1));  // starts over
  EXPECT_FALSE(press(1.0));  // too late: arms again instead
  EXPECT_TRUE(press(0.1));
}

TEST(GuardedButton, UnguardedFiresOnEachPressEdge) {
  GuardedButton b;
  EXPECT_TRUE(b.update(true, 0.02));
  EXPECT_FALSE(b.update(true, 0.02));
  EXPECT_FALSE(b.update(false, 0.02));
  EXPECT_TRUE(b.update(true, 0.02));
}

// [SECTION] gamepad mapping

TEST(GamepadMapping, AxisSignMaxSpeedAndContinuousDeadband) {
  AxisMap a{1, -1.0, 0.5, 0.05};
  GamepadState pad;
  pad.present = true;
  pad.axes[1] = -1.0f;  // stick fully up
  EXPECT_NEAR(a.apply(pad), 0.5, 1e-12);
  pad.axes[1] = 0.09f;  // inside the deadband (0.045 m/s < 0.05)
  EXPECT_EQ(a.apply(pad), 0.0);
  pad.axes[1] = -0.1001f;  // just outside: small, not a jump to 0.05
  EXPECT_GT(a.apply(pad), 0.0);
  EXPECT_LT(a.apply(pad), 0.001);
  pad.present = false;
  pad.axes[1] = -1.0f;
  EXPECT_EQ(a.apply(pad), 0.0);  // no gamepad, no motion
}

TEST(GamepadMapping, ShippedMappingLoads) {
  GamepadMapping m;
  ASSERT_EQ(load_gamepad_mapping(std::string(DERG_SOURCE_DIR) + "/assets/gamepad.yaml", m).message, "");
  EXPECT_EQ(m.forward.axis, 1);
  EXPECT_EQ(m.forward.sign, -1.0);
  EXPECT_EQ(m.take_off.button, 7);
  EXPECT_EQ(m.take_off.guard.guard, Guard::Hold);
  EXPECT_EQ(m.emergency_stop.guard.guard, Guard::DoublePress);
  EXPECT_TRUE(m.validate().ok());
}

TEST(GamepadMapping, Crazyswarm2TeleopYamlLoads) {
  GamepadMapping m;
  ASSERT_EQ(load_gamepad_mapping(std::string(DERG_TEST_DATA) + "/crazyswarm2/teleop.yaml", m).message, "");
  EXPECT_EQ(m.forward.axis, 5);
  EXPECT_DOUBLE_EQ(m.forward.max_speed, 0.5);
  EXPECT_DOUBLE_EQ(m.forward.deadband, 0.1);
  EXPECT_EQ(m.up.axis, 2);
  EXPECT_EQ(m.take_off.button, 7);
  EXPECT_EQ(m.land.button, 6);
  EXPECT_EQ(m.emergency_stop.button, 1);
  EXPECT_DOUBLE_EQ(m.take_off_height, 0.5);
}

TEST(GamepadMapping, BadValuesNameTheField) {
  GamepadMapping m;
  std::string err;
  const auto p = write_temp("derg_bad_pad.yaml", "version: 1\naxes:\n  forward: {axis: 9}\n");
  err = load_gamepad_mapping(p, m).message;
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find("axes.forward.axis"), std::string::npos) << err;
  const auto q = write_temp("derg_bad_pad2.yaml", "version: 1\nbuttons:\n  land: {button: 6, guard: sometimes}\n");
  err = load_gamepad_mapping(q, m).message;
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find("buttons.land.guard"), std::string::npos) << err;
  EXPECT_NE(err.find(":3"), std::string::npos) << err;  // the line
  err = load_gamepad_mapping("/nonexistent/pad.yaml", m).message;
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find("/nonexistent/pad.yaml"), std::string::npos);
}

TEST(GamepadMapping, SaveAndLoadRoundTrip) {
  GamepadMapping m;
  m.right.max_speed = 1.25;
  m.land.guard = {Guard::DoublePress, 1.0, 0.7};
  const auto p = (std::filesystem::temp_directory_path() / "derg_pad_rt.yaml").string();
  ASSERT_EQ(save_gamepad_mapping(p, m).message, "");
  GamepadMapping r;
  ASSERT_EQ(load_gamepad_mapping(p, r).message, "");
  EXPECT_DOUBLE_EQ(r.right.max_speed, 1.25);
  EXPECT_EQ(r.land.guard.guard, Guard::DoublePress);
  EXPECT_DOUBLE_EQ(r.land.guard.window, 0.7);
}

TEST(OperatorInput, KeyboardMovesAndGuardsTakeOff) {
  OperatorInput op;
  InputEvents ev;
  ev.dt = 0.02;
  ev.keys_down.set(kKeyW);
  Intent in = op.update(ev, true);
  EXPECT_DOUBLE_EQ(in.forward, 0.5);
  EXPECT_FALSE(op.update(ev, false).forward != 0.0);  // ImGui has the keyboard: ignored
  ev.keys_down.reset();
  ev.keys_down.set(kKeyT);
  int fired = 0;
  for (int i = 0; i < 40; ++i) fired += op.update(ev, true).take_off;  // 0.8 s
  EXPECT_EQ(fired, 0);
  for (int i = 0; i < 20; ++i) fired += op.update(ev, true).take_off;
  EXPECT_EQ(fired, 1);
}

// [SECTION] picking and dragging

namespace {

struct Rig {
  scene::Camera cam;
  int w = 1000, h = 700;
  std::vector<Vec3> bodies{{0.0, 0.0, 1.0}, {0.6, 0.0, 1.0}, {-1.0, 1.0, 1.5}};
  std::vector<Vec3> targets = bodies;
  std::vector<int> sel;
  MouseTeleop mt;
  Rig() {
    cam.target = Vec3(0, 0, 1);
    cam.distance = 5.0;
  }
  MouseTeleop::View view() {
    MouseTeleop::View v;
    v.cam = &cam;
    v.width = w;
    v.height = h;
    v.bodies = bodies;
    v.targets = targets;
    return v;
  }
  scene::Vec2 px(const Vec3& x) {
    scene::Vec2 p;
    EXPECT_TRUE(cam.project(x, w, h, p));
    return p;
  }
  MouseTeleop::Output frame(const scene::Vec2& p, bool down, bool shift = false, double wheel = 0.0, bool free = true) {
    InputEvents ev;
    ev.mouse_x = p.x();
    ev.mouse_y = p.y();
    ev.mouse_down[kMouseLeft] = down;
    ev.shift = shift;
    ev.wheel = wheel;
    auto v = view();
    v.mouse_free = free;
    auto out = mt.update(ev, v, sel);
    for (const auto& [a, r] : out.targets) targets[static_cast<std::size_t>(a)] = r;
    return out;
  }
};

}  // namespace

TEST(Pick, NearestHitAlongTheRay) {
  Rig r;
  Vec3 o, d;
  const auto p = r.px(r.bodies[1]);
  r.cam.ray(p.x(), p.y(), r.w, r.h, o, d);
  const PickHit h = pick(o, d, r.bodies, {}, 0.1, 0.08);
  EXPECT_EQ(h.agent, 1);
  EXPECT_FALSE(h.on_target);
  std::vector<Vec3> tg{{5, 5, 5}, {0.6, 0.0, 1.0}, {5, 5, 5}};
  EXPECT_TRUE(pick(o, d, r.bodies, tg, 0.1, 0.08).on_target);  // a target at the body wins
  Vec3 o2, d2;
  r.cam.ray(2.0, 2.0, r.w, r.h, o2, d2);
  EXPECT_EQ(pick(o2, d2, r.bodies, {}, 0.1, 0.08).agent, -1);
}

TEST(MouseTeleop, DragMovesTheTargetOnItsHorizontalPlane) {
  Rig r;
  r.frame(r.px(r.bodies[0]), false);
  r.frame(r.px(r.bodies[0]), true);
  EXPECT_EQ(r.sel, std::vector<int>{0});
  const Vec3 goal(1.5, 0.8, 1.0);
  for (int k = 1; k <= 10; ++k) r.frame(r.px(r.bodies[0] + (goal - r.bodies[0]) * k / 10.0), true);
  EXPECT_TRUE(r.mt.dragging());
  r.frame(r.px(goal), false);
  EXPECT_NEAR((r.targets[0] - goal).norm(), 0.0, 1e-6);
  EXPECT_EQ(r.targets[1], r.bodies[1]);  // others untouched
}

TEST(MouseTeleop, ShiftDragAndWheelChangeAltitudeOnly) {
  Rig r;
  const auto p0 = r.px(r.bodies[0]);
  r.frame(p0, false);
  r.frame(p0, true);
  r.frame(scene::Vec2(p0.x(), p0.y() - 10), true, true);
  r.frame(scene::Vec2(p0.x(), p0.y() - 80), true, true);  // up the screen with Shift
  EXPECT_TRUE(r.mt.altitude_mode());
  EXPECT_GT(r.targets[0].z(), 1.2);
  EXPECT_NEAR(r.targets[0].x(), 0.0, 1e-9);
  EXPECT_NEAR(r.targets[0].y(), 0.0, 1e-9);
  const double z = r.targets[0].z();
  const auto out = r.frame(scene::Vec2(p0.x(), p0.y() - 80), true, true, 2.0);
  EXPECT_TRUE(out.wheel_used);
  EXPECT_NEAR(r.targets[0].z(), z + 0.2, 1e-9);
  r.frame(scene::Vec2(p0.x(), p0.y() - 80), false);
}

TEST(MouseTeleop, BoxSelectThenGroupDragKeepsTheShape) {
  Rig r;
  const auto a = r.px(r.bodies[0]), b = r.px(r.bodies[1]);
  const scene::Vec2 c0(std::min(a.x(), b.x()) - 30, std::min(a.y(), b.y()) - 30);
  const scene::Vec2 c1(std::max(a.x(), b.x()) + 30, std::max(a.y(), b.y()) + 30);
  r.frame(c0, false);
  r.frame(c0, true);
  r.frame(c1, true);
  EXPECT_TRUE(r.mt.box_selecting());
  r.frame(c1, false);
  EXPECT_EQ(r.sel, (std::vector<int>{0, 1}));
  const Vec3 shape = r.targets[1] - r.targets[0];
  const Vec3 goal(-0.5, -0.7, 1.0);
  r.frame(a, true);
  for (int k = 1; k <= 8; ++k) r.frame(r.px(r.bodies[0] + (goal - r.bodies[0]) * k / 8.0), true);
  r.frame(r.px(goal), false);
  EXPECT_EQ(r.sel, (std::vector<int>{0, 1}));  // a drag keeps the group selected
  EXPECT_NEAR((r.targets[0] - goal).norm(), 0.0, 1e-6);
  EXPECT_NEAR((r.targets[1] - r.targets[0] - shape).norm(), 0.0, 1e-9);
  EXPECT_EQ(r.targets[2], r.bodies[2]);
}

TEST(MouseTeleop, ShiftClickTogglesAndEmptyClickClears) {
  Rig r;
  r.frame(r.px(r.bodies[0]), true);
  r.frame(r.px(r.bodies[0]), false);
  r.frame(r.px(r.bodies[2]), true, true);
  r.frame(r.px(r.bodies[2]), false, true);
  EXPECT_EQ(r.sel, (std::vector<int>{0, 2}));
  r.frame(r.px(r.bodies[0]), true, true);
  r.frame(r.px(r.bodies[0]), false, true);
  EXPECT_EQ(r.sel, (std::vector<int>{2}));
  r.frame(scene::Vec2(3, 3), true);
  r.frame(scene::Vec2(3, 3), false);
  EXPECT_TRUE(r.sel.empty());
}

TEST(MouseTeleop, IgnoresPressesImGuiTook) {
  Rig r;
  const auto p = r.px(r.bodies[0]);
  r.frame(p, true, false, 0.0, false);
  r.frame(scene::Vec2(p.x() + 100, p.y()), true, false, 0.0, true);
  r.frame(scene::Vec2(p.x() + 100, p.y()), false);
  EXPECT_TRUE(r.sel.empty());
  EXPECT_EQ(r.targets[0], r.bodies[0]);
}

TEST(MouseTeleop, TargetsStayInsideTheBounds) {
  Rig r;
  r.frame(r.px(r.bodies[0]), true);
  auto v = r.view();
  for (int k = 1; k <= 10; ++k) r.frame(r.px(Vec3(0.0 + 0.5 * k, 0.0, 1.0)), true);
  (void)v;
  MouseTeleop::View vb = r.view();
  EXPECT_LE(r.targets[0].x(), vb.bound_max.x());
  // Tight bounds clamp the group.
  Rig q;
  q.frame(q.px(q.bodies[0]), true);
  InputEvents ev;
  const auto far = q.px(Vec3(3.0, 0.0, 1.0));
  ev.mouse_x = far.x();
  ev.mouse_y = far.y();
  ev.mouse_down[kMouseLeft] = true;
  MouseTeleop::View tv = q.view();
  tv.bound_min = Vec3(-2, -2, 0);
  tv.bound_max = Vec3(2, 2, 2.5);
  const auto out = q.mt.update(ev, tv, q.sel);
  ASSERT_FALSE(out.targets.empty());
  EXPECT_LE(out.targets[0].second.x(), 2.0 + 1e-12);
}

// [SECTION] event scripts

TEST(EventScript, ParsesAndReportsTheLine) {
  EventScript s;
  std::string err;
  const Error parsed = parse_event_script(
      "fixed_dt 0.02\nat 3 move 10 20\nat 1 key Space # pause\n"
      "at 5 move_world 1 2 3\nat 6 screenshot /tmp/x.png\nat 7 quit\n",
      "s.txt", s);
  ASSERT_EQ(parsed.message, "");
  EXPECT_DOUBLE_EQ(s.fixed_dt, 0.02);
  ASSERT_EQ(s.actions.size(), 5u);
  EXPECT_EQ(s.actions[0].kind, ScriptAction::Kind::Key);  // sorted by frame
  EXPECT_EQ(s.actions[0].key, kKeySpace);
  EXPECT_EQ(s.last_frame(), 7);
  err = parse_event_script("at 1 move 10\n", "s.txt", s).message;
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find("s.txt:1"), std::string::npos) << err;
  err = parse_event_script("\nat 2 key NoSuchKey\n", "s.txt", s).message;
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find("s.txt:2"), std::string::npos) << err;
  EXPECT_EQ(key_from_name("F1"), kKeyF1);
  EXPECT_EQ(key_from_name("right"), kKeyRight);
}

TEST(MoverDrag, RayMeetsAPersonsBodyOnItsSideAndTopOnly) {
  const MoverBody b{1.0, 2.0, 0.25, 1.8};
  // Horizontal ray at 1 m height along +x toward the body: enters at x = 0.75.
  EXPECT_NEAR(ray_mover(Vec3(-1.0, 2.0, 1.0), Vec3::UnitX(), b, 0.0), 1.75, 1e-12);
  // Passing 0.3 m beside it, or above its top, or below the floor: no hit.
  EXPECT_LT(ray_mover(Vec3(-1.0, 2.3, 1.0), Vec3::UnitX(), b, 0.0), 0.0);
  EXPECT_LT(ray_mover(Vec3(-1.0, 2.0, 1.9), Vec3::UnitX(), b, 0.0), 0.0);
  EXPECT_LT(ray_mover(Vec3(-1.0, 2.0, -0.1), Vec3::UnitX(), b, 0.0), 0.0);
  // Straight down onto its head from 3 m: enters the top at 1.8 m.
  EXPECT_NEAR(ray_mover(Vec3(1.1, 2.0, 3.0), -Vec3::UnitZ(), b, 0.0), 1.2, 1e-12);
  // Pointing away: no hit behind the origin.
  EXPECT_LT(ray_mover(Vec3(-1.0, 2.0, 1.0), -Vec3::UnitX(), b, 0.0), 0.0);
  // A raised floor lifts the body with it.
  EXPECT_LT(ray_mover(Vec3(-1.0, 2.0, 0.2), Vec3::UnitX(), b, 0.5), 0.0);
  EXPECT_NEAR(ray_mover(Vec3(-1.0, 2.0, 2.0), Vec3::UnitX(), b, 0.5), 1.75, 1e-12);
}
