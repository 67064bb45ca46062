// Feedback-linearising PD+g controller of the tilted hexrotor (docs/theory.md §16.2).
#include "core/control/hex_controller.h"

#include "core/model/hexrotor.h"

#include <algorithm>
#include <cmath>

namespace derg::control {

ControlOutput hex_control(const model::VehicleParams& prm, const LeeGains& g, const model::QuadState& s,
                          const Vec3& v_ref) {
  const Vec3 e = s.p - v_ref;
  const Vec3 Fw = prm.mass * Vec3(-g.kp_xy * e.x() - g.kd_xy * s.v.x(), -g.kp_xy * e.y() - g.kd_xy * s.v.y(),
                                  prm.gravity - g.kp_z * e.z() - g.kd_z * s.v.z());
  const Mat3 R = s.q.toRotationMatrix();
  const Mat3 Rd = Eigen::AngleAxisd(g.yaw, Vec3::UnitZ()).toRotationMatrix();
  const Mat3 E = 0.5 * (Rd.transpose() * R - R.transpose() * Rd);
  const Vec3 eR(E(2, 1), E(0, 2), E(1, 0));
  const Vec3 Jw = prm.inertia.cwiseProduct(s.w);
  const Vec3 tau = -g.kR.cwiseProduct(eR) - g.kw.cwiseProduct(s.w) + s.w.cross(Jw);
  Eigen::Matrix<double, 6, 1> w;
  w.head<3>() = R.transpose() * Fw;
  w.tail<3>() = tau;
  const model::HexAllocation& al = model::hex_allocation(prm);
  const Motors raw = al.Ainv * w;
  // The torques' share of each rotor: A⁻¹ [0; τ] (the reserve the DSMs' rotor rows assume).
  Eigen::Matrix<double, 6, 1> wt = Eigen::Matrix<double, 6, 1>::Zero();
  wt.tail<3>() = tau;
  const Motors share = al.Ainv * wt;

  ControlOutput out;
  out.thrust = Fw.norm();
  out.rotor_slack = 1e9;
  out.saturated = false;
  for (int i = 0; i < 6; ++i) {
    out.rotor_slack = std::min(out.rotor_slack, std::min(prm.f_max - raw[i], raw[i] - prm.f_min));
    out.f_cmd[i] = std::clamp(raw[i], prm.f_min, prm.f_max);
    out.saturated = out.saturated || out.f_cmd[i] != raw[i];
  }
  out.torque_share = share.cwiseAbs().maxCoeff();
  out.axis_angle = 0.0;  // the force is not tied to the body z axis (§16.2)
  return out;
}

}  // namespace derg::control
