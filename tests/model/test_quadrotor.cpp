// Rigid-body model: mixer, hover, quaternion norm, long flights without NaN.
#include "core/control/lee_controller.h"
#include "core/model/quadrotor.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace derg;

namespace {
// Four quadrotor motor thrusts (entries 5, 6 zero).
Motors m4(double a, double b, double c, double d) {
  Motors f = Motors::Zero();
  f.head<4>() << a, b, c, d;
  return f;
}
}  // namespace

TEST(Mixer, UnmixInvertsMixInsideLimits) {
  model::VehicleParams prm;
  const Motors f = m4(0.06, 0.08, 0.07, 0.09);
  const model::Wrench w = model::mix(prm, f);
  Motors g;
  EXPECT_TRUE(model::unmix(prm, w, g));
  EXPECT_LT((f - g).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Mixer, TorqueSignsFollowTheXLayout) {
  model::VehicleParams prm;
  // Motors 3 and 4 (left side, +y) stronger: positive roll torque about x.
  EXPECT_GT(model::mix(prm, m4(0.07, 0.07, 0.08, 0.08)).torque.x(), 0.0);
  // Motors 2 and 3 (back, −x) stronger: positive pitch torque about y (nose down is +y rotation).
  EXPECT_GT(model::mix(prm, m4(0.07, 0.08, 0.08, 0.07)).torque.y(), 0.0);
  // Motors 2 and 4 stronger: positive yaw torque.
  EXPECT_GT(model::mix(prm, m4(0.07, 0.08, 0.07, 0.08)).torque.z(), 0.0);
}

TEST(Mixer, UnmixClampsEveryMotor) {
  model::VehicleParams prm;
  Motors f;
  EXPECT_FALSE(model::unmix(prm, model::Wrench{5.0, Vec3(0.01, -0.02, 0.003)}, f));
  for (int i = 0; i < 4; ++i) {
    EXPECT_GE(f[i], prm.f_min);
    EXPECT_LE(f[i], prm.f_max);
  }
}

TEST(Model, OpenLoopHoverWithQuarterWeightPerMotorHoldsStill) {
  model::VehicleParams prm;
  model::QuadState s;
  s.p = Vec3(0.3, -0.2, 1.0);
  const Motors f = prm.hover_motors();
  for (int k = 0; k < 10000; ++k) model::rk4_step(prm, f, 1e-3, 0.0, s);  // 10 s
  EXPECT_LT((s.p - Vec3(0.3, -0.2, 1.0)).norm(), 1e-9);
  EXPECT_LT(s.v.norm(), 1e-10);
  EXPECT_LT(s.w.norm(), 1e-12);
}

// With equal motor thrusts (no torque) and no rotation the attitude stays put and the
// acceleration is the thrust along the body z axis (third column of R) minus gravity: one RK4
// step from rest gives v = a·dt exactly. Any attitude, including upside down.
TEST(Model, ThrustActsAlongTheBodyZAxisAtAnyAttitude) {
  model::VehicleParams prm;
  for (int k = 0; k < 200; ++k) {
    const double a = 0.37 * k, b = 0.61 * k + 0.2, c = 1.13 * k;
    const Quat q = Quat(Eigen::AngleAxisd(a, Vec3::UnitZ())) * Quat(Eigen::AngleAxisd(b, Vec3::UnitY())) *
                   Quat(Eigen::AngleAxisd(c, Vec3::UnitX()));
    model::QuadState s;
    s.p = Vec3(0, 0, 1);
    s.q = q;
    const Motors f = m4(0.1 + 0.001 * k, 0.1 + 0.001 * k, 0.1 + 0.001 * k, 0.1 + 0.001 * k);
    s.f = f;
    const double dt = 1e-3;
    model::rk4_step(prm, f, dt, -100.0, s);
    const Vec3 acc = (f.sum() / prm.mass) * q.toRotationMatrix().col(2) - Vec3(0, 0, prm.gravity);
    EXPECT_LT((s.v - acc * dt).norm(), 1e-12) << k;
    EXPECT_LT((s.p - Vec3(0, 0, 1) - 0.5 * acc * dt * dt).norm(), 1e-12) << k;
    EXPECT_LT(s.q.angularDistance(q), 1e-12) << k;
  }
}

// A tumbling drone (uneven thrusts, body rates up to 40 rad/s): 1 ms RK4 steps agree with 1 µs
// steps to far below anything physical, so the stage normalisation costs no accuracy.
TEST(Model, OneMillisecondStepsMatchFineStepsWhileTumbling) {
  model::VehicleParams prm;
  for (const double rate : {3.0, 15.0, 40.0}) {
    model::QuadState a;
    a.p = Vec3(0, 0, 1);
    a.w = Vec3(rate, -0.6 * rate, 0.3 * rate);
    a.q = Quat(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()));
    const Motors f = m4(0.09, 0.07, 0.08, 0.06);
    a.f = f;
    model::QuadState b = a;
    for (int k = 0; k < 20; ++k) model::rk4_step(prm, f, 1e-3, -100.0, a);     // 20 ms
    for (int k = 0; k < 20000; ++k) model::rk4_step(prm, f, 1e-6, -100.0, b);  // the same, fine
    EXPECT_LT((a.p - b.p).norm(), 1e-9) << rate;
    EXPECT_LT((a.v - b.v).norm(), 1e-7) << rate;
    EXPECT_LT(a.q.angularDistance(b.q), 1e-7) << rate;
    EXPECT_LT((a.w - b.w).norm(), 1e-6 * rate) << rate;
  }
}

TEST(Model, ClosedLoopHoverCommandsQuarterWeightOnEachMotor) {
  model::VehicleParams prm;
  control::LeeGains g;
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.0);
  s.f = prm.hover_motors();
  control::ControlOutput u;
  for (int k = 0; k < 5000; ++k) {  // 10 s at 500 Hz control, 1 kHz physics
    u = control::lee_control(prm, g, s, Vec3(0.0, 0.0, 1.0));
    model::rk4_step(prm, u.f_cmd, 1e-3, 0.0, s);
    model::rk4_step(prm, u.f_cmd, 1e-3, 0.0, s);
  }
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(u.f_cmd[i], prm.mass * prm.gravity / 4.0, 1e-12);
  EXPECT_LT((s.p - Vec3(0.0, 0.0, 1.0)).norm(), 1e-9);
}

TEST(Model, FreeFallAcceleratesAtGravityAndLandsOnTheFloor) {
  model::VehicleParams prm;
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.0);
  for (int k = 0; k < 200; ++k) model::rk4_step(prm, Motors::Zero(), 1e-3, 0.0, s);  // 0.2 s
  EXPECT_NEAR(s.p.z(), 1.0 - 0.5 * prm.gravity * 0.04, 1e-9);
  for (int k = 0; k < 1000; ++k) model::rk4_step(prm, Motors::Zero(), 1e-3, 0.0, s);
  EXPECT_TRUE(s.landed);
  EXPECT_DOUBLE_EQ(s.p.z(), 0.0);
}

TEST(Model, MotorLagFollowsFirstOrderResponse) {
  model::VehicleParams prm;
  prm.motor_tau = 0.02;
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.0);
  s.f = m4(0.05, 0.05, 0.05, 0.05);
  const Motors cmd = m4(0.1, 0.1, 0.1, 0.1);
  for (int k = 0; k < 20; ++k) model::rk4_step(prm, cmd, 1e-3, 0.0, s);  // one time constant
  const double expect = 0.1 - 0.05 * std::exp(-1.0);
  EXPECT_NEAR(s.f[0], expect, 1e-9);
}

TEST(Model, QuaternionStaysUnitAndNothingIsNaNOver60sOfAggressiveFlight) {
  model::VehicleParams prm;
  prm.motor_tau = 0.015;
  control::LeeGains g;
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.2);
  s.f = prm.hover_motors();
  double worst = 0.0;
  Vec3 ref;
  for (int k = 0; k < 30500; ++k) {  // 61 s at 500 Hz
    // A set-point that jumps around a 3 m square every 2 s (held for the last second), and
    // sweeps the yaw.
    const int leg = (std::min(k, 29999) / 1000) % 4;
    ref = Vec3(leg == 1 || leg == 2 ? 1.5 : -1.5, leg >= 2 ? 1.5 : -1.5, 1.0 + 0.3 * (leg % 2));
    g.yaw = 0.5 * std::sin(0.001 * k);
    const auto u = control::lee_control(prm, g, s, ref);
    for (int i = 0; i < 2; ++i) model::rk4_step(prm, u.f_cmd, 1e-3, -100.0, s);
    worst = std::max(worst, std::abs(s.q.norm() - 1.0));
    ASSERT_TRUE(s.p.allFinite() && s.v.allFinite() && s.w.allFinite() && s.f.allFinite()) << "step " << k;
    ASSERT_TRUE(s.q.coeffs().allFinite()) << "step " << k;
  }
  EXPECT_LT(worst, 1e-9);
  // Still under control: upright and close to the last set-point.
  EXPECT_GT((s.q * Vec3::UnitZ()).z(), 0.9);
  EXPECT_LT((s.p - ref).norm(), 0.3);
}

TEST(Params, ValidateNamesTheBadField) {
  model::VehicleParams prm;
  EXPECT_EQ(prm.validate().message, "");
  prm.mass = std::nan("");
  EXPECT_NE(prm.validate().message.find("mass"), std::string::npos);
  prm = {};
  prm.f_max = 0.05;  // 4 × 0.05 N < m g
  EXPECT_NE(prm.validate().message.find("weight"), std::string::npos);
}
