// Tilted hexrotor: allocation and rigid-body integration (docs/theory.md §16.1).
#include "core/model/hexrotor.h"

#include "core/model/quadrotor.h"
#include "core/model/rk4_state.h"

#include <Eigen/LU>
#include <cmath>

namespace derg::model {

const HexAllocation& hex_allocation(const VehicleParams& prm) {
  thread_local double key[3] = {-1.0, -1.0, -1.0};
  thread_local HexAllocation cache;
  if (key[0] == prm.arm_length && key[1] == prm.tilt && key[2] == prm.thrust_to_torque) return cache;
  for (int i = 0; i < 6; ++i) {
    const double g = i * M_PI / 3.0;
    const double sign = (i % 2 == 0) ? 1.0 : -1.0;
    const double a = sign * prm.tilt;
    const Vec3 d(std::sin(a) * std::sin(g), -std::sin(a) * std::cos(g), std::cos(a));
    const Vec3 r(prm.arm_length * std::cos(g), prm.arm_length * std::sin(g), 0.0);
    cache.A.block<3, 1>(0, i) = d;
    cache.A.block<3, 1>(3, i) = r.cross(d) - sign * prm.thrust_to_torque * d;
  }
  cache.Ainv = cache.A.inverse();
  key[0] = prm.arm_length;
  key[1] = prm.tilt;
  key[2] = prm.thrust_to_torque;
  return cache;
}

Motors hex_hover_motors(const VehicleParams& prm) {
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
  w[2] = prm.mass * prm.gravity;
  return hex_allocation(prm).Ainv * w;
}

void hex_mix(const VehicleParams& prm, const Motors& f, Vec3& force, Vec3& torque) {
  const Eigen::Matrix<double, 6, 1> w = hex_allocation(prm).A * f;
  force = w.head<3>();
  torque = w.tail<3>();
}

namespace {

using Y = RigidBodyVec<Motors>;  // the integrated state and its time derivative
using D = RigidBodyVec<Motors>;

D derivative(const VehicleParams& prm, const Motors& f_cmd, const Y& y) {
  const bool lag = prm.motor_tau > 0.0;
  Vec3 F, tau;
  hex_mix(prm, lag ? y.f : f_cmd, F, tau);
  const Quat q = Quat(y.q[0], y.q[1], y.q[2], y.q[3]).normalized();
  D d;
  d.p = y.v;
  d.v = (q * F) / prm.mass - Vec3(0.0, 0.0, prm.gravity);
  const double qw = y.q[0], qx = y.q[1], qy = y.q[2], qz = y.q[3];
  const double wx = y.w.x(), wy = y.w.y(), wz = y.w.z();
  d.q = 0.5 * Vec4(-qx * wx - qy * wy - qz * wz, qw * wx + qy * wz - qz * wy, qw * wy - qx * wz + qz * wx,
                   qw * wz + qx * wy - qy * wx);
  const Vec3 Jw = prm.inertia.cwiseProduct(y.w);
  d.w = (tau - y.w.cross(Jw)).cwiseQuotient(prm.inertia);
  d.f = lag ? Motors((f_cmd - y.f) / prm.motor_tau) : Motors(Motors::Zero());
  return d;
}

}  // namespace

void hex_rk4_step(const VehicleParams& prm, const Motors& f_cmd, double dt, double floor_z, QuadState& s) {
  const bool lag = prm.motor_tau > 0.0;
  if (s.landed) {
    Vec3 F, tau;
    hex_mix(prm, lag ? s.f : f_cmd, F, tau);
    if ((s.q * F).z() <= prm.mass * prm.gravity) return hold_landed(prm, f_cmd, dt, s);
    s.landed = false;
  }
  const Y y0{s.p, s.v, Vec4(s.q.w(), s.q.x(), s.q.y(), s.q.z()), s.w, s.f};
  const D k1 = derivative(prm, f_cmd, y0);
  const D k2 = derivative(prm, f_cmd, axpy(y0, 0.5 * dt, k1));
  const D k3 = derivative(prm, f_cmd, axpy(y0, 0.5 * dt, k2));
  const D k4 = derivative(prm, f_cmd, axpy(y0, dt, k3));
  const Y y1 = rk4_combine(y0, dt, k1, k2, k3, k4);
  s.p = y1.p;
  s.v = y1.v;
  s.q = Quat(y1.q[0], y1.q[1], y1.q[2], y1.q[3]).normalized();
  s.w = y1.w;
  s.f = lag ? y1.f : f_cmd;
  touch_down(floor_z, s);
}

}  // namespace derg::model
