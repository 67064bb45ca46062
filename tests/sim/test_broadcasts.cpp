// Broadcasts of landing and disarmed drones (docs/robustness.md §7): a governed neighbour that
// crosses under a drone falling with its motors off, or under one touching down, keeps 2R.
#include "core/sim/flight_modes.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

using namespace derg;

namespace {

sim::SimConfig two(const Vec3& a, const Vec3& b) {
  sim::SimConfig c;
  for (const Vec3& p : {a, b}) {
    sim::AgentSetup s;
    s.p0 = p;
    s.params.motor_tau = 0.02;
    c.agents.push_back(s);
  }
  return c;
}

// Smallest centre distance of the pair over the run, measured at every step end.
struct Pair {
  double min_d = 1e9;
  std::uint64_t violations = 0;
};

}  // namespace

TEST(Broadcasts, FallMessageCoversTheFallToTheFloor) {
  model::VehicleParams prm;
  prm.motor_tau = 0.02;
  governor::GovernorConfig g;
  model::QuadState x;
  x.p = Vec3(0.3, -0.2, 2.0);
  x.v = Vec3(0.5, 0.0, 0.4);
  x.f = prm.hover_motors();
  governor::Message m;
  sim::fall_message(x, prm, 0.0, g, m);
  EXPECT_NEAR(m.p0.z(), 2.0, 1e-12);
  EXPECT_NEAR(m.p1.z(), 0.0, 1e-12);
  // The fall itself (motors off at once) stays within the capsule.
  model::QuadState y = x;
  y.f.setZero();
  prm.motor_tau = 0.0;
  for (int k = 0; k < 2000 && !y.landed; ++k) {
    model::rk4_step(prm, Motors::Zero(), 1e-3, 0.0, y);
    const Vec3 ab = m.p1 - m.p0;
    const double s = std::clamp((y.p - m.p0).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    EXPECT_LE((y.p - (m.p0 + s * ab)).norm(), m.radius) << "t = " << k * 1e-3;
  }
  EXPECT_TRUE(y.landed);
}

// A drone at 2 m is disarmed while a governed neighbour at 0.8 m flies under it; over a sweep of
// disarm times the pair never comes closer than 2R when the fall set, first heard, does not cross
// the neighbour's committed tube (docs/robustness.md §7), for both protocols; the other stops are
// reported. The same sweep in
// direct mode (nothing keeps them apart) collides, so the sweep does meet the falling drone.
TEST(Broadcasts, NeighbourKeepsClearOfADisarmedDrone) {
  for (governor::Protocol proto : {governor::Protocol::Tubes, governor::Protocol::Spheres}) {
    double worst = 1e9, worst_direct = 1e9, worst_unguarded = 1e9;
    int guaranteed = 0, unguarded = 0;
    for (int k = 0; k <= 10; ++k) {
      const double t_stop = 0.1 * k;
      for (bool governed : {true, false}) {
        sim::SimConfig c = two(Vec3(0.0, 0.0, 2.0), Vec3(-1.2, 0.0, 0.8));
        c.governor.protocol = proto;
        c.use_governor = governed;
        sim::Simulation s(c);
        s.set_target(1, Vec3(1.2, 0.0, 0.8));
        double min_d = 1e9, slack = 1e9;
        bool stopped = false;
        int since = -1;  // steps since the stop
        while (s.time() < 4.0) {
          if (!stopped && s.time() >= t_stop - 1e-12) stopped = s.emergency_stop(0);
          s.step();
          if (stopped && ++since == 2) slack = s.record().agents[1].gov.min_agent_slack;
          min_d = std::min(min_d, (s.states()[0].p - s.states()[1].p).norm());
        }
        // An emergency stop is unannounced: when the fall set, first heard, already overlaps the
        // neighbour's committed tube (pair slack < 0 in its first update after the stop), its
        // governor can only freeze a reference whose tube is already committed, and nothing is
        // guaranteed (docs/robustness.md §7, "Emergency stop"). Those stops are reported, not
        // asserted; the guarantee is asserted for the others.
        if (governed && slack < 0.0) {
          ++unguarded;
          worst_unguarded = std::min(worst_unguarded, min_d);
          std::printf(
              "[broadcasts] %s, stop at %.1f s: NOT GUARANTEED (the fall crosses the committed tube): pair slack "
              "%.3f m at the first update, min distance %.3f m, violations %llu\n",
              governor::kProtocolNames[static_cast<int>(proto)], t_stop, slack, min_d,
              static_cast<unsigned long long>(s.violation_count()));
          continue;
        }
        if (governed) {
          ++guaranteed;
          worst = std::min(worst, min_d);
          EXPECT_EQ(s.violation_count(), 0u) << "stop at " << t_stop << " s";
        } else {
          worst_direct = std::min(worst_direct, min_d);
        }
      }
    }
    std::printf(
        "[broadcasts] %s, disarmed drone above a crossing neighbour: %d stops guaranteed, min distance %.3f m; "
        "%d not guaranteed, min distance %.3f m; direct %.3f m (2R = 0.2 m)\n",
        governor::kProtocolNames[static_cast<int>(proto)], guaranteed, worst, unguarded, worst_unguarded, worst_direct);
    // The early stops (before the neighbour has committed a tube under the drone) are guaranteed.
    EXPECT_GE(guaranteed, 3) << "the sweep must exercise the guaranteed case";
    EXPECT_GE(worst, 0.2);
    EXPECT_LT(worst_direct, 0.2);
  }
}

// A drone lands from 1 m while a governed neighbour at 0.16 m crosses its landing point, started at
// a sweep of times so that it meets the touch-down; the pair never comes closer than 2R.
TEST(Broadcasts, NeighbourKeepsClearOfATouchDown) {
  double worst = 1e9;
  for (int k = 0; k <= 12; ++k) {
    const double t_go = 0.25 * k;
    sim::SimConfig c = two(Vec3(0.0, 0.0, 1.0), Vec3(-1.0, 0.0, 0.16));
    sim::Simulation s(c);
    s.land(0);
    bool sent = false;
    double min_d = 1e9;
    while (s.time() < 8.0) {
      if (!sent && s.time() >= t_go - 1e-12) sent = s.set_target(1, Vec3(1.0, 0.0, 0.16));
      s.step();
      min_d = std::min(min_d, (s.states()[0].p - s.states()[1].p).norm());
    }
    worst = std::min(worst, min_d);
    EXPECT_EQ(s.violation_count(), 0u) << "neighbour sent at " << t_go << " s";
    EXPECT_EQ(s.mode(0), sim::FlightMode::Disarmed) << "the landing ends";
  }
  std::printf("[broadcasts] neighbour crossing under a touch-down: min distance %.3f m (2R = 0.2 m)\n", worst);
  EXPECT_GE(worst, 0.2);
}
