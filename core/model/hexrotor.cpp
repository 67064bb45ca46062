// Tilted hexrotor: allocation and rigid-body integration (docs/theory.md §16.1).
#include "core/model/hexrotor.h"

#include "core/model/quadrotor.h"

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

struct Y {
  Vec3 p, v;
  Vec4 q;  // (w, x, y, z), not necessarily unit inside a step
  Vec3 w;
  Motors f;
};
struct D {
  Vec3 dp, dv;
  Vec4 dq;
  Vec3 dw;
  Motors df;
};

Y axpy(const Y& y, double h, const D& d) {
  return Y{y.p + h * d.dp, y.v + h * d.dv, y.q + h * d.dq, y.w + h * d.dw, y.f + h * d.df};
}

D derivative(const VehicleParams& prm, const Motors& f_cmd, const Y& y) {
  const bool lag = prm.motor_tau > 0.0;
  Vec3 F, tau;
  hex_mix(prm, lag ? y.f : f_cmd, F, tau);
  const Quat q = Quat(y.q[0], y.q[1], y.q[2], y.q[3]).normalized();
  D d;
  d.dp = y.v;
  d.dv = (q * F) / prm.mass - Vec3(0.0, 0.0, prm.gravity);
  const double qw = y.q[0], qx = y.q[1], qy = y.q[2], qz = y.q[3];
  const double wx = y.w.x(), wy = y.w.y(), wz = y.w.z();
  d.dq = 0.5 * Vec4(-qx * wx - qy * wy - qz * wz, qw * wx + qy * wz - qz * wy, qw * wy - qx * wz + qz * wx,
                    qw * wz + qx * wy - qy * wx);
  const Vec3 Jw = prm.inertia.cwiseProduct(y.w);
  d.dw = (tau - y.w.cross(Jw)).cwiseQuotient(prm.inertia);
  d.df = lag ? Motors((f_cmd - y.f) / prm.motor_tau) : Motors(Motors::Zero());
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
  const double h6 = dt / 6.0;
  s.p = y0.p + h6 * (k1.dp + 2.0 * k2.dp + 2.0 * k3.dp + k4.dp);
  s.v = y0.v + h6 * (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv);
  const Vec4 q = y0.q + h6 * (k1.dq + 2.0 * k2.dq + 2.0 * k3.dq + k4.dq);
  s.q = Quat(q[0], q[1], q[2], q[3]).normalized();
  s.w = y0.w + h6 * (k1.dw + 2.0 * k2.dw + 2.0 * k3.dw + k4.dw);
  s.f = lag ? Motors(y0.f + h6 * (k1.df + 2.0 * k2.df + 2.0 * k3.df + k4.df)) : f_cmd;
  touch_down(floor_z, s);
}

}  // namespace derg::model
