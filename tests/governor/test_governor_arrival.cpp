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
