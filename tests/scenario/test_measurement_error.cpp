// Bounded measurement error (docs/robustness.md §4): with the error at its bound and in the
// worst direction every step (the measured state pushed away from the nearest wall or drone, so
// the controller carries the body towards it), or as a slow bias, the margins derived from
// governor.error_position / error_velocity keep every body clear; without them the same error
// drives a body into the wall.
#include "core/scenario/loader.h"
#include "core/scenario/session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

using namespace derg;

namespace {

scenario::Scenario load(const std::string& text) {
  Error err;
  scenario::Scenario sc = scenario::load_scenario_from_string(text, "measurement_error", err);
  EXPECT_TRUE(err.message.empty()) << err.message;
  return sc;
}

// One drone dragged through the +x wall; the error pushes its measurement away from the wall.
// Without the error margin means without any position margin: the model-gap margin
// (docs/robustness.md §5) is off then too.
std::string wall_scenario(const char* dsm, const char* mode, double eps_p, double eps_v, double margin_p,
                          double margin_v) {
  char buf[1200];
  std::snprintf(buf, sizeof buf,
                "version: 1\nname: wall\nduration: 8\nagent_radius: 0.1\n"
                "room: {min: [-2, -2, 0], max: [2, 2, 2.5]}\n"
                "noise: {mode: %s, position_bound: %g, velocity_bound: %g}\n"
                "governor: {dsm: %s, error_position: %g, error_velocity: %g, model_margin_auto: %s}\n"
                "agents:\n  - {name: a, position: [0, 0, 1.2]}\n"
                "targets:\n  - {agent: a, waypoints: [{t: 0.1, p: [5, 0.3, 1.2]}]}\n",
                mode, eps_p, eps_v, dsm, margin_p, margin_v, margin_p > 0.0 ? "true" : "false");
  return buf;
}

// Four drones swapping across the centre (pairs head-on), both protocols, with the model-gap
// cover on top of the error margin: μ_p = 0.228 m. Spheres fly with sphere_radius 0.6 m: the
// default 0.4 m leaves 0.17 m of own set, where the own-set term caps the speed near 0.2 m/s and
// they end 0.50 m and 0.90 m from their targets after the 14 s (no stall; docs/robustness.md §5
// "Cost").
std::string swap_scenario(const char* dsm, const char* protocol, const char* mode, double eps_p, double eps_v) {
  char buf[1600];
  std::snprintf(buf, sizeof buf,
                "version: 1\nname: swap4\nduration: 14\nagent_radius: 0.1\n"
                "room: {min: [-3, -3, 0], max: [3, 3, 2.5]}\n"
                "noise: {mode: %s, position_bound: %g, velocity_bound: %g}\n"
                "governor: {dsm: %s, protocol: %s, error_position: %g, error_velocity: %g, model_margin_auto: true, "
                "sphere_radius: %s}\n"
                "agents:\n"
                "  - {name: a, position: [-1.5, 0, 1.2]}\n  - {name: b, position: [1.5, 0, 1.2]}\n"
                "  - {name: c, position: [0, -1.5, 1.2]}\n  - {name: d, position: [0, 1.5, 1.2]}\n"
                "targets:\n"
                "  - {agent: a, waypoints: [{t: 0.1, p: [1.5, 0, 1.2]}]}\n"
                "  - {agent: b, waypoints: [{t: 0.1, p: [-1.5, 0, 1.2]}]}\n"
                "  - {agent: c, waypoints: [{t: 0.1, p: [0, 1.5, 1.2]}]}\n"
                "  - {agent: d, waypoints: [{t: 0.1, p: [0, -1.5, 1.2]}]}\n",
                mode, eps_p, eps_v, dsm, protocol, eps_p, eps_v, std::string(protocol) == "tubes" ? "0.4" : "0.6");
  return buf;
}

struct Outcome {
  std::uint64_t violations = 0;
  double min_sep = 1e9, min_clear = 1e9;  // m
  double worst_arrival = 0.0;             // largest final distance of a body to its target, m
};

Outcome run(const scenario::Scenario& sc) {
  scenario::Session s(sc);
  while (s.sim().time() < sc.duration - 1e-9) s.step();
  Outcome o;
  const scenario::RunSummary sum = s.summary();
  o.violations = sum.violations;
  o.min_sep = sum.min_separation;
  o.min_clear = sum.min_clearance;
  for (const scenario::TargetCommand& c : sc.script)
    if (c.kind == scenario::CommandKind::Target)
      o.worst_arrival = std::max(o.worst_arrival, (s.sim().states()[static_cast<std::size_t>(c.agent)].p - c.r).norm());
  return o;
}

}  // namespace

// The error at the bound, with no margin for it, carries the body into the wall: the error model
// matters, and the tests below could fail.
TEST(MeasurementError, AdversarialErrorWithoutMarginHitsTheWall) {
  const Outcome o = run(load(wall_scenario("optimal_lyapunov", "adversarial", 0.06, 0.1, 0.0, 0.0)));
  std::printf("no margin: %llu violations, min clearance %.4f m\n", static_cast<unsigned long long>(o.violations),
              o.min_clear);
  EXPECT_GT(o.violations, 0u);
  EXPECT_LT(o.min_clear, 0.0);
}

// With the margins for the bound, every DSM keeps the body out of the wall.
TEST(MeasurementError, AdversarialErrorAtTheBoundKeepsEveryDsmOutOfTheWall) {
  for (const char* dsm : {"lyapunov", "optimal_lyapunov", "trajectory"}) {
    const Outcome o = run(load(wall_scenario(dsm, "adversarial", 0.06, 0.1, 0.06, 0.1)));
    std::printf("%s: %llu violations, min clearance %.4f m\n", dsm, static_cast<unsigned long long>(o.violations),
                o.min_clear);
    EXPECT_EQ(o.violations, 0u) << dsm;
    EXPECT_GE(o.min_clear, 0.0) << dsm;
  }
}

TEST(MeasurementError, SlowBiasAtTheBoundKeepsTheBodyOutOfTheWall) {
  for (const char* dsm : {"lyapunov", "trajectory"}) {
    const Outcome o = run(load(wall_scenario(dsm, "bias", 0.06, 0.1, 0.06, 0.1)));
    EXPECT_EQ(o.violations, 0u) << dsm;
    EXPECT_GE(o.min_clear, 0.0) << dsm;
  }
}

// Four drones swapping head-on with the error pushing each measurement away from its nearest
// neighbour: no contact, and every drone still arrives.
TEST(MeasurementError, AdversarialErrorInASwapNoContactBothProtocols) {
  for (const char* protocol : {"spheres", "tubes"}) {
    for (const char* dsm : {"optimal_lyapunov", "trajectory"}) {
      const Outcome o = run(load(swap_scenario(dsm, protocol, "adversarial", 0.05, 0.1)));
      std::printf("%s/%s: %llu violations, min separation %.4f m, worst arrival %.3f m\n", dsm, protocol,
                  static_cast<unsigned long long>(o.violations), o.min_sep, o.worst_arrival);
      EXPECT_EQ(o.violations, 0u) << dsm << "/" << protocol;
      EXPECT_GE(o.min_sep, 0.2) << dsm << "/" << protocol;
      EXPECT_LT(o.worst_arrival, 0.2) << dsm << "/" << protocol;
    }
  }
}

// Drone a is sent onto drone b, which holds its place: the pair stops with its objects a δ layer
// apart. The error, pushing each measurement away from the other drone, brings the bodies into
// contact without the margin (each body sits about ε_p + (k_d/k_p)·ε_v nearer the other than its
// measurement says); with it, the broadcast radii hold the true positions. Without the margin
// means without any position margin: the model-gap margin (docs/robustness.md §5) is off then.
std::string onto_scenario(const char* protocol, double margin_p, double margin_v) {
  char buf[1200];
  std::snprintf(buf, sizeof buf,
                "version: 1\nname: onto\nduration: 8\nagent_radius: 0.1\n"
                "room: {min: [-3, -3, 0], max: [3, 3, 2.5]}\n"
                "noise: {mode: adversarial, position_bound: 0.05, velocity_bound: 0.1}\n"
                "governor: {protocol: %s, alpha_a: 0, error_position: %g, error_velocity: %g, model_margin_auto: %s}\n"
                "agents:\n  - {name: a, position: [-1.5, 0, 1.2]}\n  - {name: b, position: [0.5, 0, 1.2]}\n"
                "targets:\n  - {agent: a, waypoints: [{t: 0.1, p: [0.5, 0, 1.2]}]}\n"
                "  - {agent: b, waypoints: [{t: 0.1, p: [0.5, 0, 1.2]}]}\n",
                protocol, margin_p, margin_v, margin_p > 0.0 ? "true" : "false");
  return buf;
}

TEST(MeasurementError, AdversarialErrorBetweenTwoDronesNeedsTheMargin) {
  for (const char* protocol : {"spheres", "tubes"}) {
    const Outcome bare = run(load(onto_scenario(protocol, 0.0, 0.0)));
    const Outcome covered = run(load(onto_scenario(protocol, 0.05, 0.1)));
    std::printf("%s: no margin %llu violations, min separation %.4f m; margin %llu violations, %.4f m\n", protocol,
                static_cast<unsigned long long>(bare.violations), bare.min_sep,
                static_cast<unsigned long long>(covered.violations), covered.min_sep);
    EXPECT_GT(bare.violations, 0u) << protocol;
    EXPECT_EQ(covered.violations, 0u) << protocol;
    EXPECT_GE(covered.min_sep, 0.2) << protocol;
  }
}

// A bound the thrust budget or the own set cannot absorb is refused, naming the fields.
TEST(MeasurementError, BoundsTheMarginsCannotCoverAreRefused) {
  Error err;
  scenario::load_scenario_from_string(
      "version: 1\nname: x\nagents:\n  - {name: a, position: [0, 0, 1]}\n"
      "governor: {error_position: 0.1, error_velocity: 1.0}\n",
      "x", err);
  ASSERT_FALSE(err.message.empty());
  EXPECT_NE(err.message.find("error_position"), std::string::npos) << err.message;
  EXPECT_NE(err.message.find("error_velocity"), std::string::npos) << err.message;
}
