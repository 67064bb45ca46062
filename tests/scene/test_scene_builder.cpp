// Scene builder: each layer adds its primitives, margin colours, violation colour, trails,
// communication graph, navigation-field slice, HUD content.
#include "core/scene/scene_builder.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace derg;
using scene::Color;
using scene::DrawList;
using scene::Layers;
using scene::SceneBuilder;

namespace {

Layers none() {
  Layers l;
  l.room = l.floor_grid = l.obstacles = l.drones = l.targets = l.references = l.trails = false;
  l.safety = l.prediction = l.nav_field = l.comm_graph = l.labels = l.hud = false;
  return l;
}

sim::SimConfig config(int n) {
  sim::SimConfig cfg;
  for (int i = 0; i < n; ++i) {
    sim::AgentSetup a;
    a.p0 = Vec3(-1.0 + 0.7 * i, 0.0, 1.0);
    a.name = "cf" + std::to_string(i + 1);
    cfg.agents.push_back(a);
  }
  cfg.world.cylinders.push_back({1.2, 1.2, 0.2});
  return cfg;
}

sim::StepRecord record(const sim::SimConfig& cfg) {
  sim::StepRecord rec;
  rec.t = 1.25;
  for (const auto& a : cfg.agents) {
    sim::AgentRecord r;
    r.p = a.p0;
    r.v = a.p0 + Vec3(0.05, 0, 0);
    r.r = a.p0 + Vec3(0.5, 0.2, 0.1);
    r.gov.delta = cfg.governor.kappa;  // unconstrained
    r.gov.tube_p0 = r.v;
    r.gov.tube_p1 = r.p;
    r.gov.tube_radius = 0.15;
    r.gov.rho = Vec3(1, 0, 0);
    rec.agents.push_back(r);
  }
  return rec;
}

bool near_colour(const Color& a, const Color& b) {
  return std::abs(a.r - b.r) < 1e-6 && std::abs(a.g - b.g) < 1e-6 && std::abs(a.b - b.b) < 1e-6;
}

std::size_t primitives(const DrawList& l) {
  return l.spheres.size() + l.capsules.size() + l.ellipsoids.size() + l.cylinders.size() + l.boxes.size() +
         l.lines.size() + l.arrows.size() + l.labels.size() + l.drones.size() + l.rects.size() + l.texts.size();
}

}  // namespace

TEST(SceneBuilder, NoLayersGivesEmptyList) {
  const auto cfg = config(3);
  SceneBuilder b;
  b.options.layers = none();
  DrawList l;
  b.build(cfg, record(cfg), 640, 360, l);
  EXPECT_EQ(primitives(l), 0u);
}

TEST(SceneBuilder, EachLayerAddsItsPrimitives) {
  const auto cfg = config(3);
  const auto rec = record(cfg);
  SceneBuilder b;
  DrawList l;

  b.options.layers = none();
  b.options.layers.room = true;
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.boxes.size(), 1u);
  EXPECT_TRUE(l.boxes[0].wire);
  EXPECT_EQ(l.boxes[0].min, cfg.world.room.min);
  EXPECT_EQ(l.boxes[0].max, cfg.world.room.max);

  b.options.layers = none();
  b.options.layers.obstacles = true;
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.cylinders.size(), 1u);
  EXPECT_DOUBLE_EQ(l.cylinders[0].radius, 0.2);

  b.options.layers = none();
  b.options.layers.drones = true;
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.drones.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(l.drones[i].p, rec.agents[i].p);
    EXPECT_EQ(l.drones[i].id, i);
    EXPECT_TRUE(near_colour(l.drones[i].color, scene::agent_color(i)));
  }

  b.options.layers = none();
  b.options.layers.targets = true;
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.spheres.size(), 3u);
  EXPECT_EQ(l.spheres[1].c, rec.agents[1].r);
  EXPECT_TRUE(l.spheres[1].wire);

  b.options.layers = none();
  b.options.layers.hud = true;
  b.build(cfg, rec, 640, 360, l);
  EXPECT_FALSE(l.rects.empty());
  const bool has_time = std::any_of(l.texts.begin(), l.texts.end(), [](const scene::Text2D& t) {
    return t.text.find("t = 1.25 s") != std::string::npos;
  });
  EXPECT_TRUE(has_time);
  const bool has_name =
      std::any_of(l.texts.begin(), l.texts.end(), [](const scene::Text2D& t) { return t.text == "cf2"; });
  EXPECT_TRUE(has_name);
}

TEST(SceneBuilder, SafetyShapesFollowTheProtocol) {
  auto cfg = config(2);
  auto rec = record(cfg);
  SceneBuilder b;
  b.options.layers = none();
  b.options.layers.safety = true;
  DrawList l;

  cfg.governor.protocol = governor::Protocol::Tubes;
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.capsules.size(), 2u);
  EXPECT_EQ(l.capsules[0].a, rec.agents[0].gov.tube_p0);
  EXPECT_EQ(l.capsules[0].b, rec.agents[0].gov.tube_p1);
  EXPECT_DOUBLE_EQ(l.capsules[0].radius, 0.15);
  EXPECT_LT(l.capsules[0].color.a, 1.0f);  // translucent

  cfg.governor.protocol = governor::Protocol::Spheres;
  for (auto& a : rec.agents) a.gov.tube_radius = 0.0;  // fall back to the configured S
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.spheres.size(), 2u);
  EXPECT_EQ(l.spheres[0].c, rec.agents[0].v);
  EXPECT_DOUBLE_EQ(l.spheres[0].radius, cfg.governor.sphere_radius);
}

TEST(SceneBuilder, SafetyColourGoesRedWithMarginAndViolation) {
  auto cfg = config(3);
  cfg.governor.protocol = governor::Protocol::Spheres;
  auto rec = record(cfg);
  rec.agents[0].gov.delta = cfg.governor.kappa;  // full margin
  rec.agents[1].gov.delta = 0.0;                 // no margin
  rec.agents[2].gov.delta = cfg.governor.kappa;  // full margin but violated
  rec.agents[2].violation = true;
  SceneBuilder b;
  b.options.layers = none();
  b.options.layers.safety = true;
  DrawList l;
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.spheres.size(), 3u);
  const Color g = l.spheres[0].color, r = l.spheres[1].color, v = l.spheres[2].color;
  EXPECT_GT(g.g, 2 * g.r);
  EXPECT_GT(r.r, 3 * r.g);
  EXPECT_GT(v.r, 3 * v.g);
  EXPECT_GT(v.r, 3 * v.b);
}

TEST(SceneBuilder, MarginColourRamp) {
  const Color r = scene::margin_color(0.0), y = scene::margin_color(0.5), g = scene::margin_color(1.0);
  EXPECT_GT(r.r, 0.8f);
  EXPECT_LT(r.g, 0.3f);
  EXPECT_GT(y.r, 0.8f);
  EXPECT_GT(y.g, 0.7f);
  EXPECT_LT(g.r, 0.3f);
  EXPECT_GT(g.g, 0.7f);
  // Clamped outside [0, 1] and for NaN.
  EXPECT_TRUE(near_colour(scene::margin_color(-3.0), r));
  EXPECT_TRUE(near_colour(scene::margin_color(7.0), g));
  EXPECT_TRUE(near_colour(scene::margin_color(std::nan("")), r));
}

TEST(SceneBuilder, AgentMarginIsDeltaOverKappa) {
  auto cfg = config(1);
  sim::AgentRecord a;
  a.gov.delta = 0.25 * cfg.governor.kappa;
  EXPECT_NEAR(scene::agent_margin(cfg, a), 0.25, 1e-12);
  a.gov.delta = 10.0 * cfg.governor.kappa;
  EXPECT_DOUBLE_EQ(scene::agent_margin(cfg, a), 1.0);
  a.violation = true;
  EXPECT_DOUBLE_EQ(scene::agent_margin(cfg, a), 0.0);
}

TEST(SceneBuilder, CommunicationGraphRespectsRange) {
  auto cfg = config(4);  // x = -1, -0.3, 0.4, 1.1: neighbours 0.7 m apart
  const auto rec = record(cfg);
  SceneBuilder b;
  b.options.layers = none();
  b.options.layers.comm_graph = true;
  DrawList l;
  cfg.channel.range = 0.75;
  b.build(cfg, rec, 640, 360, l);
  EXPECT_EQ(l.lines.size(), 3u);  // chain 0-1, 1-2, 2-3
  cfg.channel.range = 1e9;
  b.build(cfg, rec, 640, 360, l);
  EXPECT_EQ(l.lines.size(), 6u);  // complete graph
  b.options.max_graph_edges = 2;
  b.build(cfg, rec, 640, 360, l);
  EXPECT_EQ(l.lines.size(), 2u);
}

TEST(SceneBuilder, FieldSliceUsesTheFieldFunction) {
  auto cfg = config(2);
  const auto rec = record(cfg);
  SceneBuilder b;
  b.options.layers = none();
  b.options.layers.nav_field = true;
  b.options.field_agent = 1;
  DrawList l;
  // Without a field function: only the recorded ρ at the agent's reference.
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.arrows.size(), 1u);
  EXPECT_EQ(l.arrows[0].from, rec.agents[1].v);

  int calls = 0;
  b.options.field_spacing = 0.5;
  b.options.field = [&](int agent, const Vec3& v, Vec3& rho) {
    EXPECT_EQ(agent, 1);
    EXPECT_NEAR(v.z(), rec.agents[1].v.z(), 1e-12);  // slice at the agent's height
    ++calls;
    rho = Vec3(0, 1, 0);
    return true;
  };
  b.build(cfg, rec, 640, 360, l);
  const int expected = 8 * 8;  // 4 m room / 0.5 m
  EXPECT_EQ(calls, expected);
  ASSERT_EQ(static_cast<int>(l.arrows.size()), expected);
  for (const auto& a : l.arrows) {
    EXPECT_NEAR((a.to - a.from).normalized().dot(Vec3(0, 1, 0)), 1.0, 1e-9);
    EXPECT_LE((a.to - a.from).norm(), 0.9 * 0.5 + 1e-9);
  }
}

TEST(TrailHistory, KeepsRecentPointsOldestFirst) {
  scene::TrailHistory t(5, 0.01);
  sim::StepRecord rec;
  rec.agents.resize(2);
  for (int k = 0; k < 8; ++k) {
    rec.agents[0].p = Vec3(0.1 * k, 0, 1);
    rec.agents[1].p = Vec3(0, 0, 1);  // never moves: one point
    t.push(rec);
  }
  std::vector<Vec3> pts;
  t.points(0, pts);
  ASSERT_EQ(pts.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(pts[k].x(), 0.1 * (k + 3), 1e-12);
  t.points(1, pts);
  EXPECT_EQ(pts.size(), 1u);
  t.clear();
  t.points(0, pts);
  EXPECT_TRUE(pts.empty());
}

TEST(SceneBuilder, TrailsLayerDrawsTheHistory) {
  const auto cfg = config(1);
  auto rec = record(cfg);
  SceneBuilder b;
  b.options.layers = none();
  b.options.layers.trails = true;
  for (int k = 0; k < 4; ++k) {
    rec.agents[0].p = Vec3(0.1 * k, 0, 1);
    b.observe(rec);
  }
  DrawList l;
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.lines.size(), 3u);
  EXPECT_LT(l.lines.front().color.a, l.lines.back().color.a);  // older segments fade
}

TEST(SceneBuilder, TrailsAreThinnedToTheSegmentBudget) {
  const auto cfg = config(2);
  auto rec = record(cfg);
  SceneBuilder b;
  b.options.layers = none();
  b.options.layers.trails = true;
  for (int k = 0; k < 21; ++k) {  // 21 points, 20 segments per agent
    rec.agents[0].p = Vec3(0.1 * k, 0, 1);
    rec.agents[1].p = Vec3(0.1 * k, 1, 1);
    b.observe(rec);
  }
  DrawList l;
  b.build(cfg, rec, 640, 360, l);
  EXPECT_EQ(l.lines.size(), 40u);     // within budget: every segment
  b.options.max_trail_segments = 10;  // 5 per agent: every 4th point
  b.build(cfg, rec, 640, 360, l);
  ASSERT_EQ(l.lines.size(), 10u);
  // Agent 0's thinned trail still runs from the oldest to the newest point, without gaps.
  EXPECT_NEAR((l.lines[0].a - Vec3(0.0, 0, 1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((l.lines[4].b - Vec3(2.0, 0, 1)).norm(), 0.0, 1e-12);
  for (int k = 1; k < 5; ++k) EXPECT_EQ(l.lines[k].a, l.lines[k - 1].b);
  EXPECT_LT(l.lines[0].color.a, l.lines[4].color.a);  // older segments still fade
}

TEST(SceneBuilder, FieldSliceKeepsToItsPointBudget) {
  auto cfg = config(1);
  cfg.world.room.min = Vec3(-4.5, -4.5, 0);
  cfg.world.room.max = Vec3(4.5, 4.5, 2.5);
  const auto rec = record(cfg);
  SceneBuilder b;
  b.options.layers = none();
  b.options.layers.nav_field = true;
  b.options.field_spacing = 0.25;  // 36 x 36 points in a 9 m room
  b.options.field = [](int, const Vec3&, Vec3& rho) {
    rho = Vec3(1, 0, 0);
    return true;
  };
  DrawList l;
  b.build(cfg, rec, 640, 360, l);
  EXPECT_LE(l.arrows.size(), 400u);  // the default budget
  EXPECT_GE(l.arrows.size(), 300u);  // ... and the spacing widened no more than needed
  b.options.field_max_points = 2000;
  b.build(cfg, rec, 640, 360, l);
  EXPECT_EQ(l.arrows.size(), 36u * 36u);  // within budget: the spacing asked for
}

TEST(SceneBuilder, LiveSimulationBeforeTheFirstStep) {
  auto cfg = config(2);
  cfg.governor.zeta_a = 0.5;  // the two agents, 0.7 m apart, within each other's reach
  sim::Simulation s(cfg);
  const sim::StepRecord rec = scene::current_record(s);
  ASSERT_EQ(rec.agents.size(), 2u);
  EXPECT_NEAR((rec.agents[1].p - cfg.agents[1].p0).norm(), 0.0, 1e-12);
  SceneBuilder b;
  DrawList l;
  b.build(s, 640, 360, l);
  EXPECT_EQ(l.drones.size(), 2u);
  // After steps the live inboxes drive the graph: the two agents hear each other.
  for (int k = 0; k < 5; ++k) s.step();
  b.options.layers = none();
  b.options.layers.comm_graph = true;
  b.build(s, 640, 360, l);
  EXPECT_EQ(l.lines.size(), 1u);
}

TEST(SceneBuilder, FieldSliceSamplesTheGovernor) {
  sim::SimConfig cfg;
  sim::AgentSetup a;
  a.p0 = Vec3(0, 0, 1);
  cfg.agents.push_back(a);
  sim::Simulation s(cfg);
  const Vec3 r(-1.5, 0, 1);
  ASSERT_TRUE(s.set_target(0, r));
  for (int k = 0; k < 10; ++k) s.step();
  SceneBuilder b;
  b.options.layers = none();
  b.options.layers.nav_field = true;
  b.options.field_agent = 0;
  b.options.field_spacing = 0.5;
  DrawList l;
  b.build(s, 640, 360, l);
  EXPECT_TRUE(b.field_error().empty()) << b.field_error();
  ASSERT_EQ(l.arrows.size(), 64u);  // every grid point has a field
  // Away from walls and the target the field is the unit attraction towards r (§2.1).
  int checked = 0;
  for (const auto& ar : l.arrows) {
    const Vec3 mid = 0.5 * (ar.from + ar.to);
    if (mid.x() < -1.0 || mid.x() > 1.3 || std::abs(mid.y()) > 1.3) continue;
    const Vec3 want = (r - mid).normalized();
    EXPECT_GT((ar.to - ar.from).normalized().dot(want), 0.9) << "at " << mid.transpose();
    ++checked;
  }
  EXPECT_GE(checked, 10);
  // Near the +x wall (slack 2 − 1.75 − R_a = 0.15 m < ζ_w) the wall repulsion adds to the
  // attraction, which also points to −x here: the field is longer than the unit attraction.
  const Vec3 wall_pt(1.75, 0.25, 1.0);
  const auto near = std::min_element(l.arrows.begin(), l.arrows.end(), [&](const auto& x, const auto& y) {
    return (0.5 * (x.from + x.to) - wall_pt).norm() < (0.5 * (y.from + y.to) - wall_pt).norm();
  });
  EXPECT_LT((near->to - near->from).x(), 0.0);
  EXPECT_GT((near->to - near->from).norm(), 1.1 * b.options.field_arrow) << "no wall repulsion in the field";
}

// docs/theory.md §16 "Drawing": each vehicle type is drawn with its own airframe.
TEST(SceneBuilder, EachVehicleTypeIsDrawnWithItsAirframe) {
  for (int t = 0; t < 3; ++t) {
    const auto type = static_cast<model::VehicleType>(t);
    sim::SimConfig cfg = config(2);
    for (sim::AgentSetup& a : cfg.agents) a.params = model::vehicle_preset(type);
    const sim::StepRecord rec = record(cfg);
    SceneBuilder b;
    b.options.layers = none();
    b.options.layers.drones = true;
    DrawList l;
    b.build(cfg, rec, 640, 360, l);
    ASSERT_EQ(l.drones.size(), 2u);
    const scene::Drone& d = l.drones[1];
    EXPECT_EQ(d.rotors, type == model::VehicleType::Hexrotor ? 6 : 4) << model::kVehicleTypeNames[t];
    EXPECT_EQ(d.tilt, cfg.agents[1].params.tilt);
    EXPECT_EQ(d.legs, type == model::VehicleType::F450);
    EXPECT_NEAR(d.arm, b.options.drone_scale * cfg.agents[1].params.arm_length, 1e-12)
        << "drawn at the airframe's size";
  }
}
