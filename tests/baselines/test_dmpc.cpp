// The priority-based D-MPC (docs/theory.md §8.2) flown with full dynamics (§8.3): the
// lower-priority drone of a head-on pair climbs over the other; a swap's violations and minimum
// separation are what the simulation's states say (the baseline is heuristic: no assertion that
// it is safe); the D-ERG and the D-MPC fly the same workload through one function.
#include "core/baselines/compare.h"
#include "core/baselines/dmpc.h"
#include "core/scenario/crossing_workload.h"
#include "core/scenario/swap_workload.h"

#include <gtest/gtest.h>

#include <cmath>

namespace derg::baselines {
namespace {

// Two drones 4 m apart at one altitude, each with its goal at the other's start.
scenario::SwapWorkload head_on() {
  scenario::SwapWorkload w;
  w.sim.agent_radius = 0.15;
  w.sim.world.room.min = Vec3(-3.5, -1.5, 0);
  w.sim.world.room.max = Vec3(3.5, 1.5, 3);
  for (double x : {-2.0, 2.0}) {
    sim::AgentSetup a;
    a.p0 = Vec3(x, 0, 1.2);
    w.sim.agents.push_back(a);
    w.goals.push_back(Vec3(-x, 0, 1.2));
  }
  return w;
}

TEST(Dmpc, InvalidConfigurationNamesTheField) {
  DmpcConfig c;
  c.broadcast_rate = 0;
  c.mpc.horizon = 1;
  Error err;
  EXPECT_EQ(PriorityDmpc::create(c, 2, err), nullptr);
  EXPECT_NE(err.message.find("dmpc.broadcast_rate = 0"), std::string::npos) << err.message;
  EXPECT_NE(err.message.find("mpc.horizon = 1"), std::string::npos) << err.message;
}

TEST(Dmpc, TrajectoryMessageInterpolatesAndHolds) {
  TrajectoryMsg m;
  m.t0 = 1.0;
  m.p = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 2, 0)};
  EXPECT_TRUE(m.at(0.5, 0.1).isApprox(Vec3(0, 0, 0)));
  EXPECT_TRUE(m.at(1.05, 0.1).isApprox(Vec3(0.5, 0, 0)));
  EXPECT_TRUE(m.at(1.15, 0.1).isApprox(Vec3(1, 1, 0)));
  EXPECT_TRUE(m.at(9.0, 0.1).isApprox(Vec3(1, 2, 0)));
}

// Drone 1 (lower priority) climbs over drone 0 while their horizontal distance is small; drone 0
// never yields. Both reach their goals; no collision.
TEST(Dmpc, LowerPriorityDroneYieldsByClimbing) {
  const scenario::SwapWorkload w = head_on();
  FlightOptions o;
  o.duration = 20;
  o.threads = 1;
  double closest_xy = 1e9, dz_at_closest = 0, min_dz_close = 1e9;
  Error err;
  const FlightResult r = fly(w, Method::Dmpc, o, err, [&](const sim::Simulation& s) {
    const Vec3 a = s.states()[0].p, b = s.states()[1].p;
    const double dxy = std::hypot(a.x() - b.x(), a.y() - b.y());
    if (dxy < closest_xy) {
      closest_xy = dxy;
      dz_at_closest = b.z() - a.z();
    }
    if (dxy < 0.3) min_dz_close = std::min(min_dz_close, b.z() - a.z());
    EXPECT_LT(std::abs(a.z() - 1.2), 0.05) << "drone 0 (highest priority) left its altitude at " << s.time();
  });
  ASSERT_TRUE(err.ok()) << err.message;
  EXPECT_LT(closest_xy, 0.3);      // they do cross
  EXPECT_GT(dz_at_closest, 0.35);  // drone 1 above drone 0 as they pass
  EXPECT_GT(min_dz_close, 0.3);    // and above by more than 2R all the while they overlap
  EXPECT_GT(r.yields, 0u);
  EXPECT_EQ(r.violations, 0u);
  EXPECT_GT(r.makespan, 0.0) << "arrived " << r.arrived;
  EXPECT_GT(r.qps, 0u);
  EXPECT_GT(r.us_per_qp, 0.0);
}

// A swap of 8 on a sphere with the D-MPC: the reported violations and minimum separation equal
// an independent recomputation from the states at every step end (the simulation also checks
// between step ends, so its totals can only be larger).
TEST(Dmpc, SwapReportsViolationsFromTheStates) {
  scenario::SwapSpec spec;
  spec.agents = 8;
  const scenario::SwapWorkload w = scenario::make_swap(spec);
  FlightOptions o;
  o.duration = 12;
  o.threads = 2;
  const double two_r = 2.0 * w.sim.agent_radius;
  std::uint64_t end_pairs = 0, record_end_pairs = 0;
  double min_sep = 1e9;
  Error err;
  const FlightResult r = fly(w, Method::Dmpc, o, err, [&](const sim::Simulation& s) {
    const int n = s.num_agents();
    double step_min = 1e9;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const double d = (s.states()[i].p - s.states()[j].p).norm();
        step_min = std::min(step_min, d);
        end_pairs += d < two_r;
      }
    min_sep = std::min(min_sep, step_min);
    for (const sim::Violation& v : s.record().violations)
      record_end_pairs += v.b >= 0 && std::abs(v.t - s.record().t) < 1e-9;
    // The record's nearest distance (within its 0.5 m search) is this step's minimum, or closer
    // at the substep between step ends.
    if (step_min < 0.5) {
      EXPECT_LE(s.record().min_separation, step_min + 1e-12);
    }
  });
  ASSERT_TRUE(err.ok()) << err.message;
  EXPECT_EQ(record_end_pairs, end_pairs);
  EXPECT_GE(r.violations, end_pairs);
  if (min_sep < 0.5) {
    EXPECT_LE(r.min_separation, min_sep + 1e-12);
    EXPECT_GT(r.min_separation, min_sep - 0.01);  // one substep moves a drone by at most a few mm
  }
  std::printf("dmpc swap 8: violations %llu (step ends: %llu pairs), min separation %.3f m, arrived %.2f\n",
              static_cast<unsigned long long>(r.violations), static_cast<unsigned long long>(end_pairs),
              r.min_separation, r.arrived);
}

// The same workload through the D-ERG: it arrives with zero violations (the crossing of 8).
TEST(Compare, DergFliesTheCrossing) {
  scenario::CrossingSpec spec;
  spec.agents = 8;
  const scenario::SwapWorkload w = scenario::make_crossing(spec);
  ASSERT_EQ(w.sim.agents.size(), 8u);
  // Same distance for every drone; the streams' leading drones equally far from the centre.
  const double L = (w.goals[0] - w.sim.agents[0].p0).norm();
  for (std::size_t i = 0; i < 8; ++i) EXPECT_NEAR((w.goals[i] - w.sim.agents[i].p0).norm(), L, 1e-12);
  FlightOptions o;
  o.duration = 40;
  Error err;
  const FlightResult r = fly(w, Method::DergLyapunovTubes, o, err);
  ASSERT_TRUE(err.ok()) << err.message;
  EXPECT_EQ(r.violations, 0u);
  EXPECT_GT(r.makespan, 0.0) << "arrived " << r.arrived;
  EXPECT_GT(r.us_per_agent_step, 0.0);
  EXPECT_EQ(r.qps, 0u);
}

}  // namespace
}  // namespace derg::baselines
