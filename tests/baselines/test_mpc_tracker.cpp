// The MPC tracker alone (docs/theory.md §8.2): its QP answer respects every bound, and in the
// closed loop with the full Crazyflie dynamics and the Lee controller it reaches a goal.
#include "core/baselines/mpc_tracker.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace derg::baselines {
namespace {

MpcConfig room_config() {
  MpcConfig c;
  c.ws_min = Vec3(-2.25, -2.25, 0.25);
  c.ws_max = Vec3(2.25, 2.25, 2.75);
  return c;
}

TEST(MpcTracker, InvalidConfigurationNamesTheField) {
  MpcConfig c;
  c.dt = -1;
  c.ws_min.z() = 5.0;
  Error err;
  EXPECT_EQ(MpcTracker::create(c, err), nullptr);
  EXPECT_NE(err.message.find("mpc.dt = -1"), std::string::npos) << err.message;
  EXPECT_NE(err.message.find("mpc.ws_min[2] = 5"), std::string::npos) << err.message;
}

// From rest towards a goal 4 m away, from a fast start towards a corner, and with the speed
// scaled to 0.25 while moving: the planned inputs, speeds, accelerations and positions stay
// within their bounds. From a start that no plan can keep within them, the QP is re-solved
// without the speed and acceleration bounds, and its input and workspace bounds still hold.
TEST(MpcTracker, QpSolutionRespectsItsBounds) {
  const MpcConfig c = room_config();
  Error err;
  auto t = MpcTracker::create(c, err);
  ASSERT_TRUE(t) << err.message;
  struct Case {
    Vec3 p, vel, goal;
    double scale;
  };
  const Case cases[] = {{Vec3(-2, 0, 1.5), Vec3::Zero(), Vec3(2, 0, 1.5), 1.0},
                        {Vec3(1.5, 1.5, 1.5), Vec3(0.9, 0.9, 0.5), Vec3(5, 5, 5), 1.0},
                        {Vec3(0, 0, 1.0), Vec3(0.8, 0, 0), Vec3(-2, 0, 2.5), 0.25}};
  for (const Case& k : cases) {
    t->reset(k.p);
    t->set_reference(k.p + (c.kd_xy / c.kp_xy) * k.vel);  // no acceleration at the start
    for (int rep = 0; rep < 5; ++rep) t->solve(k.p, k.vel, k.goal, k.scale);
    for (int ax = 0; ax < 3; ++ax) {
      const double wmax = c.ref_speed_max * (ax < 2 ? k.scale : 1.0);
      for (double w : t->inputs(ax)) EXPECT_LE(std::abs(w), wmax + 1e-6) << "axis " << ax;
      for (int s = 0; s < c.horizon; ++s) {
        EXPECT_LE(std::abs(t->plan_velocity()[s][ax]), c.speed_max + 1e-4) << "axis " << ax << " step " << s;
        EXPECT_LE(std::abs(t->plan_acceleration()[s][ax]), c.accel_max + 1e-4) << "axis " << ax << " step " << s;
        EXPECT_GE(t->plan()[s + 1][ax], c.ws_min[ax] - 1e-4) << "axis " << ax << " step " << s;
        EXPECT_LE(t->plan()[s + 1][ax], c.ws_max[ax] + 1e-4) << "axis " << ax << " step " << s;
      }
    }
    EXPECT_EQ(t->stats().failed, 0u);
  }
  t->reset(Vec3(2.0, 0, 1.5));
  t->solve(Vec3(2.0, 0, 1.5), Vec3(1.0, 0, 0), Vec3(2.2, 0, 1.5), 1.0);  // 1 m/s at 0.25 m from the bound
  EXPECT_GT(t->stats().relaxed, 0u);
  for (double w : t->inputs(0)) EXPECT_LE(std::abs(w), c.ref_speed_max + 1e-6);
  for (int s = 1; s <= c.horizon; ++s) EXPECT_LE(t->plan()[s].x(), c.ws_max.x() + 1e-4) << s;
  // The first case is bound by the input limit: the planned rate is the largest allowed.
  t->reset(cases[0].p);
  t->solve(cases[0].p, cases[0].vel, cases[0].goal, 1.0);
  EXPECT_NEAR(t->inputs(0)[0], c.ref_speed_max, 1e-3);
}

// The preconditioned QP: SLSQP needs few evaluations (its first step is the exact solution).
TEST(MpcTracker, SlsqpConvergesInFewEvaluations) {
  Error err;
  auto t = MpcTracker::create(room_config(), err);
  ASSERT_TRUE(t);
  t->reset(Vec3(-2, -1, 1));
  for (int k = 0; k < 20; ++k) t->solve(Vec3(-2, -1, 1), Vec3::Zero(), Vec3(2, 1, 2), 1.0);
  const MpcStats& s = t->stats();
  EXPECT_EQ(s.qps, 60u);
  EXPECT_LT(static_cast<double>(s.evaluations) / s.qps, 10.0);
  EXPECT_EQ(s.relaxed, 0u);
}

// Closed loop with full dynamics: the set-point planned at 20 Hz, tracked by the Lee controller
// (direct mode); the drone gets within 5 cm of a goal 3 m away in less than 7 s and stays.
TEST(MpcTracker, ClosedLoopReachesTheGoal) {
  sim::SimConfig c;
  c.use_governor = false;
  c.agent_radius = 0.15;
  c.world.room.min = Vec3(-2.5, -2.5, 0);
  c.world.room.max = Vec3(2.5, 2.5, 3);
  sim::AgentSetup a;
  a.p0 = Vec3(-1.5, -1, 1);
  c.agents.push_back(a);
  sim::Simulation s(c);
  Error err;
  auto t = MpcTracker::create(room_config(), err);
  ASSERT_TRUE(t);
  t->reset(a.p0);
  const Vec3 goal(1.5, 1, 2);  // 3.7 m away
  double arrived_at = -1, max_speed = 0;
  for (int k = 0; k < 5000; ++k) {  // 10 s
    if (k % 25 == 0) t->solve(s.states()[0].p, s.states()[0].v, goal, 1.0);
    s.set_target(0, t->reference());
    t->advance(0.002);
    s.step();
    max_speed = std::max(max_speed, s.states()[0].v.cwiseAbs().maxCoeff());
    const double d = (s.states()[0].p - goal).norm();
    if (d < 0.05 && arrived_at < 0) arrived_at = s.time();
    if (arrived_at >= 0 && s.time() > arrived_at + 1.0) {
      EXPECT_LT(d, 0.05) << "left the goal at " << s.time();
    }
  }
  EXPECT_GT(arrived_at, 0.0);
  EXPECT_LT(arrived_at, 7.0);
  EXPECT_LT(max_speed, 1.15);  // per axis, bound 1 m/s (the model is not exactly the drone)
  EXPECT_EQ(s.violation_count(), 0u);
}

}  // namespace
}  // namespace derg::baselines
