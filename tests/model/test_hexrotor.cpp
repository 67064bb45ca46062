// The tilted hexrotor: allocation, hover, feedback linearisation and saturation
// (docs/theory.md §16.1, §16.2).
#include "core/control/hex_controller.h"
#include "core/model/hexrotor.h"
#include "core/model/quadrotor.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <random>

using namespace derg;

namespace {

model::VehicleParams hex() { return model::vehicle_preset(model::VehicleType::Hexrotor); }

// World-frame acceleration the motor thrusts f produce at attitude q.
Vec3 accel(const model::VehicleParams& prm, const Quat& q, const Motors& f) {
  Vec3 F, tau;
  model::hex_mix(prm, f, F, tau);
  return q * F / prm.mass - Vec3(0.0, 0.0, prm.gravity);
}

}  // namespace

TEST(Hexrotor, AllocationIsInvertibleAndWellConditioned) {
  const model::VehicleParams prm = hex();
  const model::HexAllocation& al = model::hex_allocation(prm);
  EXPECT_LT((al.A * al.Ainv - model::Mat6::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::JacobiSVD<model::Mat6> svd(al.A);
  const double cond = svd.singularValues()(0) / svd.singularValues()(5);
  std::printf("[hexrotor] allocation condition number %.1f at tilt %.2f rad\n", cond, prm.tilt);
  EXPECT_LT(cond, 100.0);
  // Without tilt the six parallel rotors cannot push sideways: A loses rank.
  model::VehicleParams flat = prm;
  flat.tilt = 0.0;
  const Eigen::JacobiSVD<model::Mat6> s0(model::hex_allocation(flat).A);
  EXPECT_LT(s0.singularValues()(5), 1e-12);
}

TEST(Hexrotor, HoverThrustsCarryTheWeightWithNoTorque) {
  const model::VehicleParams prm = hex();
  const Motors h = prm.hover_motors();
  Vec3 F, tau;
  model::hex_mix(prm, h, F, tau);
  EXPECT_NEAR(F.z(), prm.mass * prm.gravity, 1e-12);
  EXPECT_NEAR(F.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(tau.norm(), 0.0, 1e-12);
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(h[i], prm.f_min);
    EXPECT_LT(h[i], prm.f_max);
  }
  // Held open loop, the level hexrotor stays where it is.
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.0);
  s.f = h;
  for (int k = 0; k < 2000; ++k) model::rk4_step(prm, h, 1e-3, 0.0, s);
  EXPECT_LT((s.p - Vec3(0.0, 0.0, 1.0)).norm(), 1e-9);
  EXPECT_LT(s.w.norm(), 1e-9);
}

TEST(Hexrotor, FullyActuatedItPushesSidewaysWhileLevel) {
  const model::VehicleParams prm = hex();
  Eigen::Matrix<double, 6, 1> w;
  w << 0.1 * prm.mass * prm.gravity, 0.0, prm.mass * prm.gravity, 0.0, 0.0, 0.0;
  const Motors f = model::hex_allocation(prm).Ainv * w;
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(f[i], prm.f_min) << i;
    EXPECT_LT(f[i], prm.f_max) << i;
  }
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.0);
  s.f = f;
  for (int k = 0; k < 1000; ++k) model::rk4_step(prm, f, 1e-3, 0.0, s);  // 1 s
  EXPECT_NEAR(s.v.x(), 0.1 * prm.gravity, 1e-9);
  EXPECT_NEAR(s.v.z(), 0.0, 1e-9);
  EXPECT_LT(s.w.norm(), 1e-9) << "a pure force must not rotate the body";
  EXPECT_NEAR(s.q.w(), 1.0, 1e-12);
}

TEST(Hexrotor, FeedbackLinearisationIsExactWhileNoRotorSaturates) {
  const model::VehicleParams prm = hex();
  const control::LeeGains g = control::default_gains(model::VehicleType::Hexrotor);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int n = 0; n < 500; ++n) {
    model::QuadState s;
    s.p = Vec3(u(rng), u(rng), 1.0 + 0.5 * u(rng));
    s.v = 0.2 * Vec3(u(rng), u(rng), u(rng));
    s.q = Quat(Eigen::AngleAxisd(0.15 * u(rng), Vec3(u(rng), u(rng), u(rng)).normalized()));
    s.w = 0.3 * Vec3(u(rng), u(rng), u(rng));
    const Vec3 ref = s.p + 0.15 * Vec3(u(rng), u(rng), u(rng));
    const control::ControlOutput c = control::hex_control(prm, g, s, ref);
    if (c.saturated) continue;
    ++checked;
    const Vec3 e = s.p - ref;
    const Vec3 want(-g.kp_xy * e.x() - g.kd_xy * s.v.x(), -g.kp_xy * e.y() - g.kd_xy * s.v.y(),
                    -g.kp_z * e.z() - g.kd_z * s.v.z());
    EXPECT_LT((accel(prm, s.q, c.f_cmd) - want).norm(), 1e-9) << n;
    EXPECT_GE(c.rotor_slack, 0.0);
  }
  EXPECT_GT(checked, 250) << "too few unsaturated states to check";
}

TEST(Hexrotor, ClosedLoopStepFollowsTheLinearModel) {
  const model::VehicleParams prm = hex();
  const control::LeeGains g = control::default_gains(model::VehicleType::Hexrotor);
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.0);
  s.f = prm.hover_motors();
  const Vec3 ref(0.2, -0.15, 1.1);
  // The linear model ë = −k_p e − k_d ė, integrated alongside with the same hold.
  Vec3 e = s.p - ref, ed = Vec3::Zero();
  double worst = 0.0;
  const double dt = 0.002;
  for (int k = 0; k < 2500; ++k) {
    const control::ControlOutput c = control::hex_control(prm, g, s, ref);
    ASSERT_FALSE(c.saturated) << "a 0.27 m step must not saturate the rotors";
    for (int j = 0; j < 2; ++j) model::rk4_step(prm, c.f_cmd, dt / 2, 0.0, s);
    // The exact discretisation of the held acceleration over dt (the controller holds a_d).
    const Vec3 a = -Vec3(g.kp_xy, g.kp_xy, g.kp_z).cwiseProduct(e) - Vec3(g.kd_xy, g.kd_xy, g.kd_z).cwiseProduct(ed);
    e += ed * dt + 0.5 * a * dt * dt;
    ed += a * dt;
    worst = std::max(worst, (s.p - ref - e).norm());
  }
  std::printf("[hexrotor] 0.27 m step: largest deviation from the linear model %.3g m\n", worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT((s.p - ref).norm(), 1e-3);
}

TEST(Hexrotor, AFarTargetSaturatesTheRotorsAndTheCommandStaysInItsLimits) {
  const model::VehicleParams prm = hex();
  const control::LeeGains g = control::default_gains(model::VehicleType::Hexrotor);
  model::QuadState s;
  s.p = Vec3(0.0, 0.0, 1.0);
  s.f = prm.hover_motors();
  const control::ControlOutput c = control::hex_control(prm, g, s, Vec3(4.0, 0.0, 1.0));
  EXPECT_TRUE(c.saturated);
  EXPECT_LT(c.rotor_slack, 0.0);
  for (int i = 0; i < 6; ++i) {
    EXPECT_GE(c.f_cmd[i], prm.f_min);
    EXPECT_LE(c.f_cmd[i], prm.f_max);
  }
}

TEST(VehicleTypes, PresetsValidateAndTiltBelongsToTheHexrotor) {
  for (int t = 0; t < 3; ++t) {
    const model::VehicleParams p = model::vehicle_preset(static_cast<model::VehicleType>(t));
    EXPECT_FALSE(p.validate()) << model::kVehicleTypeNames[t] << ": " << p.validate().message;
    model::VehicleType back;
    ASSERT_TRUE(model::parse_vehicle_type(model::kVehicleTypeNames[t], back));
    EXPECT_EQ(back, p.type);
  }
  model::VehicleType t;
  EXPECT_FALSE(model::parse_vehicle_type("octorotor", t));
  model::VehicleParams h = hex();
  h.tilt = 0.0;
  EXPECT_NE(h.validate().message.find("tilt"), std::string::npos) << h.validate().message;
  model::VehicleParams q = model::vehicle_preset(model::VehicleType::F450);
  q.tilt = 0.3;
  EXPECT_NE(q.validate().message.find("hexrotor only"), std::string::npos) << q.validate().message;
  model::VehicleParams heavy = hex();
  heavy.mass = 9.0;  // 6 × 8 N cannot carry 88 N
  EXPECT_NE(heavy.validate().message.find("cannot hover"), std::string::npos) << heavy.validate().message;
}
