// Rigid-body quadrotor dynamics, X mixer and RK4 integration (docs/theory.md §4.1).
#include "core/model/quadrotor.h"

#include "core/model/hexrotor.h"
#include "core/model/rk4_state.h"

#include <algorithm>
#include <cmath>

namespace derg::model {

namespace {

Wrench mix4(const VehicleParams& prm, const Vec4& f);

// The integrated state (p, v, q, ω, f) and its time derivative.
using Y = RigidBodyVec<Vec4>;
using Deriv = RigidBodyVec<Vec4>;

// Reciprocals of the parameters the derivative divides by, computed once per RK4 step.
struct Inverses {
  double mass, tau;
  Vec3 inertia;
  explicit Inverses(const VehicleParams& prm)
      : mass(1.0 / prm.mass),
        tau(prm.motor_tau > 0.0 ? 1.0 / prm.motor_tau : 0.0),
        inertia(prm.inertia.cwiseInverse()) {}
};

// `fixed`: the wrench of the command when there is no motor lag (constant over the step); with
// lag (fixed = null) the wrench of the lagged thrusts y.f.
Deriv derivative(const VehicleParams& prm, const Inverses& inv, const Vec4& f_cmd, const Wrench* fixed, const Y& y) {
  Deriv d;
  // Motor thrust actually produced: the lagged state, or the command directly.
  const bool lag = prm.motor_tau > 0.0;
  const Wrench wr = fixed ? *fixed : mix4(prm, y.f);
  // Body z axis (third column of R) of the (possibly slightly non-unit) quaternion, which is
  // normalised inside the step: R = I + s [..] with s = 2/‖q‖², only the column the thrust needs.
  // A stage's quaternion is q₀ + h·k with q₀ unit and k ⊥ q₀ (q̇ = ½ q ⊗ ω), so e = ‖q‖² − 1 =
  // (h‖ω‖/2)² ≤ 1e-4 for h ≤ 1 ms and ‖ω‖ ≤ 20 rad/s: 1/‖q‖² = 1 − e + e² − … is taken to second
  // order (relative error e³ ≤ 1e-12), without a division on the critical path.
  const double qw = y.q[0], qx = y.q[1], qy = y.q[2], qz = y.q[3];
  const double e = (qw * qw + qx * qx + qy * qy + qz * qz) - 1.0;
  const double s2 = std::abs(e) < 1e-4 ? 2.0 * (1.0 - e * (1.0 - e)) : 2.0 / (1.0 + e);
  // Written out in scalars: Eigen's small vectors built from scalars and then used as packets
  // cost store-forwarding stalls here (this runs 8 times per agent per control step).
  const double a_t = wr.thrust * inv.mass;
  d.p = y.v;
  d.v.x() = a_t * (s2 * (qx * qz + qw * qy));
  d.v.y() = a_t * (s2 * (qy * qz - qw * qx));
  d.v.z() = a_t * (1.0 - s2 * (qx * qx + qy * qy)) - prm.gravity;
  // q̇ = ½ q ⊗ (0, ω)
  const double wx = y.w.x(), wy = y.w.y(), wz = y.w.z();
  d.q[0] = 0.5 * (-qx * wx - qy * wy - qz * wz);
  d.q[1] = 0.5 * (qw * wx + qy * wz - qz * wy);
  d.q[2] = 0.5 * (qw * wy - qx * wz + qz * wx);
  d.q[3] = 0.5 * (qw * wz + qx * wy - qy * wx);
  // J ω̇ = −ω × Jω + τ (principal axes)
  const double jx = prm.inertia.x() * wx, jy = prm.inertia.y() * wy, jz = prm.inertia.z() * wz;
  d.w.x() = (wr.torque.x() - (wy * jz - wz * jy)) * inv.inertia.x();
  d.w.y() = (wr.torque.y() - (wz * jx - wx * jz)) * inv.inertia.y();
  d.w.z() = (wr.torque.z() - (wx * jy - wy * jx)) * inv.inertia.z();
  if (lag) {
    for (int k = 0; k < 4; ++k) d.f[k] = (f_cmd[k] - y.f[k]) * inv.tau;
  } else {
    d.f.setZero();
  }
  return d;
}

Wrench mix4(const VehicleParams& prm, const Vec4& f) {
  const double a = prm.arm_length / std::sqrt(2.0);
  Wrench w;
  w.thrust = f.sum();
  w.torque = Vec3(a * (-f[0] - f[1] + f[2] + f[3]), a * (-f[0] + f[1] + f[2] - f[3]),
                  prm.thrust_to_torque * (-f[0] + f[1] - f[2] + f[3]));
  return w;
}

}  // namespace

Wrench mix(const VehicleParams& prm, const Motors& f) { return mix4(prm, f.head<4>()); }

bool unmix(const VehicleParams& prm, const Wrench& wr, Motors& f) {
  const double a = prm.arm_length / std::sqrt(2.0);
  const double t = wr.thrust / 4.0;
  const double x = wr.torque.x() / (4.0 * a);
  const double y = wr.torque.y() / (4.0 * a);
  const double z = wr.torque.z() / (4.0 * prm.thrust_to_torque);
  f << t - x - y - z, t - x + y + z, t + x + y - z, t + x - y + z, 0.0, 0.0;
  bool ok = true;
  for (int i = 0; i < 4; ++i) {
    const double c = std::clamp(f[i], prm.f_min, prm.f_max);
    ok &= (c == f[i]);
    f[i] = c;
  }
  return ok;
}

void rk4_step(const VehicleParams& prm, const Motors& f_cmd6, double dt, double floor_z, QuadState& s) {
  if (prm.type == VehicleType::Hexrotor) return hex_rk4_step(prm, f_cmd6, dt, floor_z, s);
  const Vec4 f_cmd = f_cmd6.head<4>();
  const Y y0{s.p, s.v, Vec4(s.q.w(), s.q.x(), s.q.y(), s.q.z()), s.w, s.f.head<4>()};
  // Landed: stay put until the thrust exceeds the weight (no contact dynamics beyond that).
  if (s.landed) {
    const double thrust = (prm.motor_tau > 0.0 ? Vec4(s.f.head<4>()) : f_cmd).sum();
    if (thrust <= prm.mass * prm.gravity) return hold_landed(prm, f_cmd6, dt, s);
    s.landed = false;
  }
  const Inverses inv(prm);
  // Without motor lag the thrusts are the command throughout the step: one wrench for all stages.
  const Wrench cmd = mix4(prm, f_cmd);
  const Wrench* fixed = prm.motor_tau > 0.0 ? nullptr : &cmd;
  const Deriv k1 = derivative(prm, inv, f_cmd, fixed, y0);
  const Deriv k2 = derivative(prm, inv, f_cmd, fixed, axpy(y0, 0.5 * dt, k1));
  const Deriv k3 = derivative(prm, inv, f_cmd, fixed, axpy(y0, 0.5 * dt, k2));
  const Deriv k4 = derivative(prm, inv, f_cmd, fixed, axpy(y0, dt, k3));
  const Y y1 = rk4_combine(y0, dt, k1, k2, k3, k4);
  s.p = y1.p;
  s.v = y1.v;
  s.q = Quat(y1.q[0], y1.q[1], y1.q[2], y1.q[3]).normalized();
  s.w = y1.w;
  if (prm.motor_tau > 0.0) s.f.head<4>() = y1.f;
  else s.f = f_cmd6;
  touch_down(floor_z, s);
}

void hold_landed(const VehicleParams& prm, const Motors& f_cmd, double dt, QuadState& s) {
  if (prm.motor_tau > 0.0) s.f += (f_cmd - s.f) * (1.0 - std::exp(-dt / prm.motor_tau));
  else s.f = f_cmd;
  s.v.setZero();
  s.w.setZero();
}

void touch_down(double floor_z, QuadState& s) {
  if (!(s.p.z() < floor_z)) return;
  s.p.z() = floor_z;
  s.v.setZero();
  s.w.setZero();
  // Level the drone, keeping its yaw.
  const double yaw =
      std::atan2(2.0 * (s.q.w() * s.q.z() + s.q.x() * s.q.y()), 1.0 - 2.0 * (s.q.y() * s.q.y() + s.q.z() * s.q.z()));
  s.q = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
  s.landed = true;
}

}  // namespace derg::model
