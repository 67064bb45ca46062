// Lee controller: the full nonlinear closed loop against the linear model ë = −k_p e − k_d ė
// the governor assumes (docs/theory.md §3.2, §4.3).
#include "core/control/lee_controller.h"
#include "core/model/quadrotor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace derg;

namespace {

// Exact solution of ë = −kp e − kd ė with e(0) = e0, ė(0) = 0.
double linear_error(double kp, double kd, double e0, double t) {
  const double disc = kd * kd - 4.0 * kp;
  if (disc < 0) {  // underdamped
    const double s = -kd / 2.0, w = std::sqrt(-disc) / 2.0;
    return e0 * std::exp(s * t) * (std::cos(w * t) - (s / w) * std::sin(w * t));
  }
  const double r1 = (-kd + std::sqrt(disc)) / 2.0, r2 = (-kd - std::sqrt(disc)) / 2.0;
  if (std::abs(r1 - r2) < 1e-12) return e0 * std::exp(r1 * t) * (1.0 - r1 * t);
  return e0 * (r2 * std::exp(r1 * t) - r1 * std::exp(r2 * t)) / (r2 - r1);
}

// Largest deviation of the nonlinear closed loop from the linear model, for a step `step`
// of the set-point, as a fraction of the step size.
double max_relative_deviation(const Vec3& step, double motor_tau, double* peak_at = nullptr) {
  model::VehicleParams prm;
  prm.motor_tau = motor_tau;
  control::LeeGains g;
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.0);
  s.f = prm.hover_motors();
  const Vec3 ref = s.p + step;
  double worst = 0.0;
  for (int k = 1; k <= 2500; ++k) {  // 5 s at 500 Hz
    const auto u = control::lee_control(prm, g, s, ref);
    EXPECT_FALSE(u.saturated) << "a small step must not saturate the motors";
    model::rk4_step(prm, u.f_cmd, 1e-3, -10.0, s);
    model::rk4_step(prm, u.f_cmd, 1e-3, -10.0, s);
    const double t = k * 2e-3;
    Vec3 lin;
    lin << linear_error(g.kp_xy, g.kd_xy, -step.x(), t), linear_error(g.kp_xy, g.kd_xy, -step.y(), t),
        linear_error(g.kp_z, g.kd_z, -step.z(), t);
    const double dev = ((s.p - ref) - lin).norm() / step.norm();
    if (dev > worst) {
      worst = dev;
      if (peak_at) *peak_at = t;
    }
  }
  return worst;
}

}  // namespace

// The tolerance: the attitude loop (about 25 rad/s) lags the translational loop (about 2.6 rad/s),
// which delays the horizontal response by roughly 1/ω_att·(2ζ) ≈ 0.06 s; on a response whose
// peak slope is about 1.3 step-sizes per second this costs up to about 8 % of the step.
// Vertical steps need no attitude change and follow the model almost exactly.
TEST(Controller, HorizontalStepFollowsTheLinearModel) {
  double at = 0;
  const double dev = max_relative_deviation(Vec3(0.1, 0.0, 0.0), 0.0, &at);
  std::printf("[controller-vs-linear] 0.1 m x step: max deviation %.2f %% of the step at t = %.3f s\n", 100 * dev, at);
  EXPECT_LT(dev, 0.08);
}

TEST(Controller, DiagonalStepFollowsTheLinearModel) {
  const double dev = max_relative_deviation(Vec3(0.1, -0.1, 0.05), 0.0);
  std::printf("[controller-vs-linear] (0.1, -0.1, 0.05) m step: max deviation %.2f %% of the step\n", 100 * dev);
  EXPECT_LT(dev, 0.08);
}

TEST(Controller, VerticalStepFollowsTheLinearModelClosely) {
  const double dev = max_relative_deviation(Vec3(0.0, 0.0, 0.1), 0.0);
  std::printf("[controller-vs-linear] 0.1 m z step: max deviation %.3f %% of the step\n", 100 * dev);
  // Only the 500 Hz sampling (zero-order hold) separates it from the model.
  EXPECT_LT(dev, 0.01);
}

TEST(Controller, WithMotorLagTheDeviationGrowsButStaysBounded) {
  const double dev = max_relative_deviation(Vec3(0.1, 0.0, 0.0), 0.015);
  std::printf("[controller-vs-linear] 0.1 m x step, 15 ms motor lag: max deviation %.2f %% of the step\n", 100 * dev);
  EXPECT_LT(dev, 0.15);
}

TEST(Controller, TracksYaw) {
  model::VehicleParams prm;
  control::LeeGains g;
  g.yaw = 1.0;
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.0);
  s.f = prm.hover_motors();
  for (int k = 0; k < 2500; ++k) {
    const auto u = control::lee_control(prm, g, s, Vec3(0.0, 0.0, 1.0));
    model::rk4_step(prm, u.f_cmd, 1e-3, -10.0, s);
    model::rk4_step(prm, u.f_cmd, 1e-3, -10.0, s);
  }
  const Vec3 x = s.q * Vec3::UnitX();
  EXPECT_NEAR(std::atan2(x.y(), x.x()), 1.0, 1e-3);
  EXPECT_LT((s.p - Vec3(0.0, 0.0, 1.0)).norm(), 1e-3);
}
