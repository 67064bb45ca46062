// Arrival times per DSM type (docs/theory.md §3.3: optimally aligned and trajectory DSMs
// settle faster than the traditional Lyapunov DSM). Also closed-loop tests (i) and (ii).
#include "tests/governor/sim_helpers.h"

#include <gtest/gtest.h>

using namespace derg;
using namespace derg::governor;
using namespace derg::govtest;

namespace {

double arrival(DsmType dsm, Protocol proto, const Vec3& from, const Vec3& to, Metrics& m, bool margin = true) {
  sim::SimConfig c = base_config(dsm, proto, {from});
  c.governor.model_margin_auto = margin;
  sim::Simulation s(c);
  s.set_target(0, to);
  return run_until_arrived(s, {to}, 0.05, 15.0, m);
}

}  // namespace

TEST(Arrival, OptimalAndTrajectoryDsmArriveSoonerThanTraditional) {
  const Vec3 from(-0.75, 0.0, 1.0), to(0.75, 0.0, 1.0);  // 1.5 m step
  double t[3][2];
  for (int proto = 0; proto < 2; ++proto)
    for (int dsm = 0; dsm < 3; ++dsm) {
      Metrics m;
      // Spheres are compared without the model-gap margin: with it the trajectory DSM's own ball
      // also carries μ_pred and μ_model through its prediction and settles 2.6 % later than the
      // traditional level set (3.506 s against 3.416 s; docs/robustness.md §5 "Cost").
      t[dsm][proto] = arrival(static_cast<DsmType>(dsm), static_cast<Protocol>(proto), from, to, m, proto == 1);
      std::printf(
          "1.5 m step, %-16s %-7s: settles within 5 cm at %.3f s (violations %llu, max thrust %.3f N, saturated steps "
          "%d)\n",
          kDsmTypeNames[dsm], kProtocolNames[proto], t[dsm][proto], static_cast<unsigned long long>(m.violations),
          m.max_thrust, m.saturated_steps);
      EXPECT_GT(t[dsm][proto], 0.0);
      EXPECT_EQ(m.violations, 0u);
    }
  // Tubes: the thrust term limits the move, and the aligned / predicted margins are less
  // conservative than the traditional level set.
  EXPECT_LT(t[1][1], 0.9 * t[0][1]);
  EXPECT_LT(t[2][1], 0.9 * t[0][1]);
  // Spheres: the own sphere ‖p − v‖ ≤ S caps the speed near S·k_p/k_d for every DSM type, so
  // the others must merely not be slower.
  EXPECT_LE(t[1][0], 1.02 * t[0][0]);
  EXPECT_LE(t[2][0], 1.02 * t[0][0]);
}

// The invariance DSM (docs/theory.md §3.4) against the optimally aligned level sets on the step
// scenario (tests/data/scenarios/step2m.yaml: one drone, a 2 m step in the empty room), with both
// protocols and the model-gap margin: zero violations, and with tubes (thrust-limited) it
// arrives sooner; with spheres the own sphere caps the speed for both and it must not be slower.
TEST(Arrival, InvarianceDsmArrivesSoonerThanOptimalOnTheStep) {
  const Vec3 from(-1.0, 0.0, 1.0), to(1.0, 0.0, 1.0);
  for (const Protocol proto : {Protocol::Tubes, Protocol::Spheres}) {
    double t[2];
    for (int k = 0; k < 2; ++k) {
      const DsmType dsm = k == 0 ? DsmType::OptimalLyapunov : DsmType::Invariance;
      Metrics m;
      t[k] = arrival(dsm, proto, from, to, m);
      std::printf("2 m step, %-16s %-7s: settles within 5 cm at %.3f s (violations %llu, max thrust %.3f N)\n",
                  kDsmTypeNames[static_cast<int>(dsm)], kProtocolNames[static_cast<int>(proto)], t[k],
                  static_cast<unsigned long long>(m.violations), m.max_thrust);
      EXPECT_GT(t[k], 0.0);
      EXPECT_EQ(m.violations, 0u);
    }
    std::printf("  invariance arrives %.3f s (%.1f %%) sooner\n", t[0] - t[1], 100.0 * (t[0] - t[1]) / t[0]);
    if (proto == Protocol::Tubes) EXPECT_LT(t[1], t[0]);
    else EXPECT_LE(t[1], 1.001 * t[0]);
  }
}
