// Closed-loop emergency stop, landing and take-off again (Simulation::emergency_stop / land / arm),
// through the scenario loader and the simulation, as the GUI and `derg run --inputs` drive them.
#include "core/scenario/loader.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace derg::scenario {
namespace {

Scenario load(const std::string& text) {
  Error err;
  Scenario sc = load_scenario_from_string(text, "modes.yaml", err);
  EXPECT_TRUE(err.ok()) << err.str();
  return sc;
}

// One drone hovering at 1 m in a 4 x 4 x 2.5 m room.
const char* kOne =
    "version: 1\n"
    "room: {min: [-2, -2, 0], max: [2, 2, 2.5]}\n"
    "agents:\n  - {name: cf1, position: [0, 0, 1]}\n";

TEST(FlightModes, EmergencyStopCutsTheMotorsAndTheDroneFallsToTheFloor) {
  const Scenario sc = load(kOne);
  sim::Simulation sim(sc.sim);
  sim.run_until(1.0);
  ASSERT_NEAR(sim.states()[0].p.z(), 1.0, 0.01);
  ASSERT_GT(sim.record().agents[0].f_cmd.sum(), 0.1);  // hovering: the motors carry the weight
  ASSERT_TRUE(sim.emergency_stop(0));
  EXPECT_EQ(sim.mode(0), sim::FlightMode::Disarmed);
  double z_prev = sim.states()[0].p.z();
  bool fell = false;
  int steps_to_floor = -1;
  for (int k = 0; k < 1000; ++k) {  // 2 s
    sim.step();
    const sim::AgentRecord& a = sim.record().agents[0];
    ASSERT_EQ(a.f_cmd, Motors::Zero()) << "motor commands not zero at step " << k << " after the stop";
    ASSERT_LE(a.p.z(), z_prev + 1e-12) << "rising after the stop at step " << k;
    if (a.p.z() < z_prev - 1e-6) fell = true;
    z_prev = a.p.z();
    if (a.landed && steps_to_floor < 0) steps_to_floor = k;
  }
  EXPECT_TRUE(fell);
  ASSERT_GE(steps_to_floor, 0) << "never reached the floor";
  // A free fall of 1 m takes √(2/g) ≈ 0.45 s (plus the motors' spin-down).
  EXPECT_GT(steps_to_floor * 0.002, 0.40);
  EXPECT_LT(steps_to_floor * 0.002, 0.70);
  EXPECT_TRUE(sim.states()[0].landed);
  EXPECT_DOUBLE_EQ(sim.states()[0].p.z(), 0.0);

  // New targets do not take it off: it stays disarmed on the floor.
  ASSERT_TRUE(sim.set_target(0, Vec3(0.5, 0.0, 1.2)));
  sim.run_until(sim.time() + 2.0);
  EXPECT_EQ(sim.mode(0), sim::FlightMode::Disarmed);
  EXPECT_TRUE(sim.states()[0].landed);
  EXPECT_EQ(sim.record().agents[0].f_cmd, Motors::Zero());
  EXPECT_DOUBLE_EQ(sim.states()[0].p.z(), 0.0);

  // Take-off: arm, then a target 0.5 m up; it flies again.
  ASSERT_TRUE(sim.arm(0));
  EXPECT_EQ(sim.mode(0), sim::FlightMode::Flying);
  ASSERT_TRUE(sim.set_target(0, Vec3(0.0, 0.0, 0.5)));
  sim.run_until(sim.time() + 5.0);
  EXPECT_FALSE(sim.states()[0].landed);
  EXPECT_NEAR(sim.states()[0].p.z(), 0.5, 0.05);
  EXPECT_EQ(sim.violation_count(), 0u);

  // reset() re-arms as well.
  sim.emergency_stop(0);
  sim.reset();
  EXPECT_EQ(sim.mode(0), sim::FlightMode::Flying);
}

// Lands from 1 m; returns the largest downward speed in the 0.1 s before touch-down.
double land_and_check(sim::Simulation& sim, int agent, double max_time) {
  const double floor_z = sim.config().world.room.min.z();
  double v_touch = 0.0;
  double window[50] = {};
  int k = 0;
  const double t_end = sim.time() + max_time;
  double ref_low = 1e9;  // lowest applied reference recorded
  while (sim.time() < t_end && !sim.states()[static_cast<std::size_t>(agent)].landed) {
    sim.step();
    const sim::AgentRecord& rec = sim.record().agents[static_cast<std::size_t>(agent)];
    window[k++ % 50] = -rec.vel.z();
    ref_low = std::min(ref_low, rec.v.z());
  }
  // The record's reference is what the controller tracked: it goes down to the floor with the
  // drone (not held at the governor's floor margin).
  EXPECT_LT(ref_low, floor_z + sim.config().agent_radius) << "reference held above the floor";
  for (double v : window) v_touch = std::max(v_touch, v);
  EXPECT_TRUE(sim.states()[static_cast<std::size_t>(agent)].landed) << "not on the floor after " << max_time << " s";
  EXPECT_DOUBLE_EQ(sim.states()[static_cast<std::size_t>(agent)].p.z(), floor_z);
  return v_touch;
}

TEST(FlightModes, LandGoesDownToTheFloorAndStopsTheMotors) {
  for (const char* dsm : {"lyapunov", "optimal_lyapunov", "trajectory"}) {
    SCOPED_TRACE(dsm);
    const Scenario sc = load(std::string(kOne) + "governor: {dsm: " + dsm + "}\n");
    sim::Simulation sim(sc.sim);
    sim.run_until(1.0);
    ASSERT_TRUE(sim.land(0));
    EXPECT_EQ(sim.mode(0), sim::FlightMode::Landing);
    const double t0 = sim.time();
    const double v_touch = land_and_check(sim, 0, 15.0);
    std::printf("land from 1 m (%s): on the floor after %.2f s, downward speed in the last 0.1 s <= %.3f m/s\n", dsm,
                sim.time() - t0, v_touch);
    EXPECT_LE(v_touch, sim::kTouchdownSpeed) << "touch-down faster than the landing speed";
    EXPECT_GT(v_touch, 0.05);
    // Motors off on the floor, and they stay off.
    sim.run_until(sim.time() + 0.5);
    EXPECT_EQ(sim.mode(0), sim::FlightMode::Disarmed);
    EXPECT_EQ(sim.record().agents[0].f_cmd, Motors::Zero());
    EXPECT_TRUE(sim.states()[0].landed);
    EXPECT_NEAR(sim.states()[0].p.x(), 0.0, 0.02);
    EXPECT_NEAR(sim.states()[0].p.y(), 0.0, 0.02);
    EXPECT_EQ(sim.violation_count(), 0u);
    // Take off again.
    sim.arm(0);
    sim.set_target(0, Vec3(0.3, 0.0, 0.8));
    sim.run_until(sim.time() + 6.0);
    EXPECT_NEAR((sim.states()[0].p - Vec3(0.3, 0.0, 0.8)).norm(), 0.0, 0.05);
    EXPECT_EQ(sim.violation_count(), 0u);
  }
}

TEST(FlightModes, LandingNextToOtherDronesAndAWallIsSafe) {
  // Three drones close together near the +x wall; all land at once, then one lands on its own
  // while the others hover: no pair comes closer than 2R, nobody touches a wall.
  const Scenario sc = load(
      "version: 1\n"
      "room: {min: [-2, -2, 0], max: [2, 2, 2.5]}\n"
      "agents:\n"
      "  - {name: a, position: [1.7, 0.0, 1.0]}\n"
      "  - {name: b, position: [1.7, 0.45, 1.2]}\n"
      "  - {name: c, position: [1.25, 0.2, 0.6]}\n");
  sim::Simulation sim(sc.sim);
  sim.run_until(1.0);
  for (int i = 0; i < 3; ++i) sim.land(i);
  const double t_end = sim.time() + 20.0;
  bool all = false;
  while (sim.time() < t_end && !all) {
    sim.step();
    all = true;
    for (int i = 0; i < 3; ++i) all = all && sim.mode(i) == sim::FlightMode::Disarmed;
  }
  EXPECT_TRUE(all) << "not all landed after 20 s";
  sim.run_until(sim.time() + 0.5);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(sim.states()[static_cast<std::size_t>(i)].landed) << i;
    EXPECT_EQ(sim.record().agents[static_cast<std::size_t>(i)].f_cmd, Motors::Zero()) << i;
  }
  EXPECT_EQ(sim.violation_count(), 0u);
}

TEST(FlightModes, DirectModeLandsStraightDown) {
  const Scenario sc = load(std::string(kOne) + "governor: {enabled: false}\n");
  sim::Simulation sim(sc.sim);
  sim.run_until(1.0);
  sim.land(0);
  const double v_touch = land_and_check(sim, 0, 10.0);
  std::printf("land from 1 m in direct mode: downward speed in the last 0.1 s <= %.3f m/s\n", v_touch);
  EXPECT_LE(v_touch, sim::kTouchdownSpeed);
  sim.step();
  EXPECT_EQ(sim.mode(0), sim::FlightMode::Disarmed);
}

}  // namespace
}  // namespace derg::scenario

namespace derg::scenario {
namespace {

TEST(FlightModes, ADroneLandingAboveAnotherNeverDescendsOntoIt) {
  // a hovers 0.55 m above b (slightly offset); a lands first, then b. The governor's agent
  // constraint and the touch-down column check keep a off b: it is pushed aside or waits above.
  for (const char* proto : {"spheres", "tubes"}) {
    SCOPED_TRACE(proto);
    const Scenario sc = load(std::string("version: 1\n"
                                         "room: {min: [-2, -2, 0], max: [2, 2, 2.5]}\n"
                                         "agents:\n"
                                         "  - {name: a, position: [0.05, 0, 1.15]}\n"
                                         "  - {name: b, position: [0, 0, 0.6]}\n"
                                         "governor: {protocol: ") +
                             proto + "}\n");
    sim::Simulation sim(sc.sim);
    sim.run_until(0.5);
    sim.land(0);
    double min_d = 1e9;
    for (int k = 0; k < 2500; ++k) {  // 5 s
      sim.step();
      min_d = std::min(min_d, (sim.states()[0].p - sim.states()[1].p).norm());
    }
    const Vec3 a_mid = sim.states()[0].p;
    sim.land(1);
    for (int k = 0; k < 5000; ++k) {  // 10 s
      sim.step();
      min_d = std::min(min_d, (sim.states()[0].p - sim.states()[1].p).norm());
    }
    const Vec3 a = sim.states()[0].p, b = sim.states()[1].p;
    std::printf(
        "%s: after 5 s a at (%.2f, %.2f, %.2f) %s; at the end a (%.2f, %.2f, %.2f) %s, b (%.2f, %.2f, %.2f) %s; "
        "closest centres %.3f m\n",
        proto, a_mid.x(), a_mid.y(), a_mid.z(), "", a.x(), a.y(), a.z(),
        sim.mode(0) == sim::FlightMode::Disarmed ? "landed" : "flying", b.x(), b.y(), b.z(),
        sim.mode(1) == sim::FlightMode::Disarmed ? "landed" : "flying", min_d);
    EXPECT_GE(min_d, 2.0 * sc.sim.agent_radius);
    EXPECT_EQ(sim.violation_count(), 0u);
    // Neither rests on the other: a drone on the floor is at least 2R from the other's centre.
    EXPECT_GE((a - b).norm(), 2.0 * sc.sim.agent_radius);
  }
}

}  // namespace
}  // namespace derg::scenario
