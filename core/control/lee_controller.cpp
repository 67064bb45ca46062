// Lee SE(3) geometric controller without integral term (docs/theory.md §4.2).
#include "core/control/lee_controller.h"

#include "core/control/hex_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace derg::control {

Error LeeGains::validate() const {
  std::ostringstream os;
  auto check = [&](const char* name, double x, double hi) {
    if (!(std::isfinite(x) && x > 0.0 && x <= hi)) {
      if (os.tellp() > 0) os << "; ";
      os << name << " = " << x << " is outside (0, " << hi << "]";
    }
  };
  check("kp_xy", kp_xy, 100.0);
  check("kp_z", kp_z, 100.0);
  check("kd_xy", kd_xy, 50.0);
  check("kd_z", kd_z, 50.0);
  for (int i = 0; i < 3; ++i) {
    check("kR", kR[i], 100.0);
    check("kw", kw[i], 100.0);
  }
  if (!std::isfinite(yaw)) {
    if (os.tellp() > 0) os << "; ";
    os << "yaw is not finite";
  }
  return Error{os.str()};
}

ControlOutput lee_control(const model::VehicleParams& prm, const LeeGains& g, const model::QuadState& s,
                          const Vec3& v_ref) {
  // Desired acceleration F_d = g e₃ + K_p (v_ref − p) − K_d ṗ  (per unit mass)
  const Vec3 e = s.p - v_ref;
  const Vec3 Fd(-g.kp_xy * e.x() - g.kd_xy * s.v.x(), -g.kp_xy * e.y() - g.kd_xy * s.v.y(),
                prm.gravity - g.kp_z * e.z() - g.kd_z * s.v.z());
  const Mat3 R = s.q.toRotationMatrix();
  const double thrust = prm.mass * Fd.dot(R.col(2));

  // Desired attitude: body z along F_d, heading ψ_d.
  const double n = Fd.norm();
  const Vec3 zd = n > 1e-9 ? Vec3(Fd / n) : Vec3::UnitZ();
  const Vec3 xc(std::cos(g.yaw), std::sin(g.yaw), 0.0);
  Vec3 yd = zd.cross(xc);
  const double ny = yd.norm();
  yd = ny > 1e-9 ? Vec3(yd / ny) : Vec3::UnitY();
  const Vec3 xd = yd.cross(zd);
  Mat3 Rd;
  Rd << xd, yd, zd;

  // e_R = ½ vee(R_dᵀ R − Rᵀ R_d),  e_ω = ω (ω_d = 0)
  const Mat3 E = 0.5 * (Rd.transpose() * R - R.transpose() * Rd);
  const Vec3 eR(E(2, 1), E(0, 2), E(1, 0));
  const Vec3 Jw = prm.inertia.cwiseProduct(s.w);
  model::Wrench wr;
  wr.thrust = std::max(thrust, 0.0);
  wr.torque = -g.kR.cwiseProduct(eR) - g.kw.cwiseProduct(s.w) + s.w.cross(Jw);

  ControlOutput out;
  out.thrust = thrust;
  out.saturated = !model::unmix(prm, wr, out.f_cmd);
  // Motor i gets T/4 ± the torque parts (model::unmix): the largest of the four deviations is
  // the share of the torque reserve this command uses (docs/theory.md §4.4).
  const double a = prm.arm_length / std::sqrt(2.0);
  const double tx = wr.torque.x() / (4.0 * a), ty = wr.torque.y() / (4.0 * a);
  const double tz = wr.torque.z() / (4.0 * prm.thrust_to_torque);
  out.torque_share =
      std::max({std::abs(tx + ty + tz), std::abs(tx - ty - tz), std::abs(tx + ty - tz), std::abs(tx - ty + tz)});
  out.axis_angle = std::acos(std::clamp(zd.dot(R.col(2)), -1.0, 1.0));
  return out;
}

ControlOutput primary_control(const model::VehicleParams& prm, const LeeGains& g, const model::QuadState& s,
                              const Vec3& v_ref) {
  if (prm.type == model::VehicleType::Hexrotor) return hex_control(prm, g, s, v_ref);
  return lee_control(prm, g, s, v_ref);
}

LeeGains default_gains(model::VehicleType t) {
  LeeGains g;  // the Crazyflie's (§4.2)
  if (t == model::VehicleType::F450) {
    // §16.4: translational ω_n = 2 rad/s, ζ = 0.75; attitude ω_n = 15 rad/s (yaw 8), ζ = 0.8 on the
    // preset inertia (0.023, 0.023, 0.043) kg m².
    g.kp_xy = g.kp_z = 4.0;
    g.kd_xy = g.kd_z = 3.0;
    g.kR = Vec3(5.2, 5.2, 2.75);
    g.kw = Vec3(0.55, 0.55, 0.55);
  } else if (t == model::VehicleType::Hexrotor) {
    // §16.4: translational ω_n = 2.45 rad/s, ζ = 0.82; attitude ω_n = 15 rad/s (yaw 8), ζ = 0.8 on
    // the preset inertia (0.033, 0.033, 0.0625) kg m².
    g.kp_xy = g.kp_z = 6.0;
    g.kd_xy = g.kd_z = 4.0;
    g.kR = Vec3(7.4, 7.4, 4.0);
    g.kw = Vec3(0.79, 0.79, 0.8);
  }
  return g;
}

}  // namespace derg::control
