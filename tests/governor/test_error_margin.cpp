// Margins of a bounded measurement error (core/governor/error_margin.h, docs/robustness.md §4).
#include "core/governor/error_margin.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace derg::governor;

TEST(ErrorMargin, ZeroBoundsGiveZeroMargins) {
  const ErrorMargins m = error_margins(7.0, 4.0, 0.0, 0.0);
  EXPECT_EQ(m.position, 0.0);
  EXPECT_EQ(m.acceleration, 0.0);
}

TEST(ErrorMargin, LinearInTheBounds) {
  const ErrorMargins a = error_margins(7.0, 4.0, 0.02, 0.05), b = error_margins(7.0, 4.0, 0.04, 0.10);
  EXPECT_NEAR(b.position, 2.0 * a.position, 1e-12);
  EXPECT_NEAR(b.acceleration, 2.0 * a.acceleration, 1e-12);
  // At t = 0 the deviation is the position error itself; the steady state of a constant error
  // adds (k_d/k_p)·ε_v: the margin covers both.
  EXPECT_GE(a.position, 0.02 + 4.0 / 7.0 * 0.05);
}

// The linear loop driven by the worst error the bound allows (initial error against the
// prediction, then a disturbance whose sign follows the impulse response backwards in time, which
// reaches the L1 bound at the chosen instant) stays within the margin and comes near it.
TEST(ErrorMargin, BoundsTheWorstCaseOfTheLinearLoop) {
  const double kp = 7.0, kd = 4.0, ep = 0.03, ev = 0.08;
  const ErrorMargins m = error_margins(kp, kd, ep, ev);
  const double dt = 1e-4, T = 6.0;
  const int n = static_cast<int>(T / dt);
  // Impulse response g(t) of position to an acceleration input (Φ₁₂), by explicit integration.
  std::vector<double> g(static_cast<std::size_t>(n) + 1);
  double x = 0.0, v = 1.0;
  for (int k = 0; k <= n; ++k) {
    g[static_cast<std::size_t>(k)] = x;
    const double a = -kp * x - kd * v;
    v += dt * a;
    x += dt * v;
  }
  // Deviation at time T with w(s) = w̄·sign(g(T − s)): ∫ |g| w̄ (the initial-error term decays).
  double worst = 0.0;
  for (int k = 0; k <= n; ++k) worst += std::abs(g[static_cast<std::size_t>(k)]) * dt;
  worst *= kp * ep + kd * ev;
  EXPECT_LE(worst, m.position);
  EXPECT_GE(worst, 0.5 * m.position);  // the bound is not vacuous
}
