// Flight modes and the landing sequence (flight_modes.h).
#include "core/sim/flight_modes.h"

#include <algorithm>

namespace derg::sim {

bool landing_column_clear(const Vec3& ref, double top, double agent_radius, int self,
                          std::span<const governor::Message* const> msgs) {
  const Eigen::Vector2d c = ref.head<2>();
  // Horizontal distance from the column to the part of segment [a, b] below `top` (none: 1e9).
  auto dist_below = [&](const Vec3& a, const Vec3& b) {
    Vec3 lo = a, hi = b;
    if (lo.z() > hi.z()) std::swap(lo, hi);
    if (lo.z() >= top) return 1e9;
    if (hi.z() > top) hi = lo + (hi - lo) * ((top - lo.z()) / (hi.z() - lo.z()));
    const Eigen::Vector2d p = lo.head<2>(), d = (hi - lo).head<2>();
    const double dd = d.squaredNorm();
    const double t = dd > 1e-18 ? std::clamp((c - p).dot(d) / dd, 0.0, 1.0) : 0.0;
    return (p + t * d - c).norm();
  };
  for (const governor::Message* mp : msgs) {
    const governor::Message& m = *mp;
    if (m.sender == self || m.sender < 0) continue;
    const double need = 2.0 * agent_radius + std::max(0.0, m.radius) + 0.05;
    if (dist_below(m.p, m.p) < need || dist_below(m.v, m.v) < need || dist_below(m.p0, m.p1) < need) return false;
  }
  return true;
}

void FlightModes::reset(std::size_t n) {
  mode_.assign(n, static_cast<std::uint8_t>(FlightMode::Flying));
  land_point_.assign(n, Vec3::Zero());
  touchdown_z_.assign(n, std::nan(""));
}

void FlightModes::stop(std::size_t i) {
  mode_[i] = static_cast<std::uint8_t>(FlightMode::Disarmed);
  touchdown_z_[i] = std::nan("");
}

bool FlightModes::start_landing(std::size_t i, const Vec3& v, double floor_z) {
  if (mode_[i] != static_cast<std::uint8_t>(FlightMode::Flying)) return false;
  land_point_[i] = Vec3(v.x(), v.y(), floor_z);
  touchdown_z_[i] = std::nan("");
  mode_[i] = static_cast<std::uint8_t>(FlightMode::Landing);
  return true;
}

bool FlightModes::arm(std::size_t i) {
  if (mode_[i] == static_cast<std::uint8_t>(FlightMode::Flying)) return false;
  mode_[i] = static_cast<std::uint8_t>(FlightMode::Flying);
  touchdown_z_[i] = std::nan("");
  return true;
}

Vec3 FlightModes::landing_reference(std::size_t i, Vec3 ref, const model::QuadState& measured, double floor_z,
                                    double agent_radius, double zeta_w, bool governed, double dt,
                                    std::span<const governor::Message* const> inbox) {
  double& zt = touchdown_z_[i];
  const double zone = floor_z + agent_radius + zeta_w;
  const bool near = std::abs(measured.p.z() - ref.z()) < 0.05 && measured.v.norm() < 0.2;
  if (std::isnan(zt) && (!governed || (ref.z() <= zone && near))) zt = std::min(ref.z(), measured.p.z());
  if (!std::isnan(zt)) {
    const bool clear = landing_column_clear(ref, zt + agent_radius, agent_radius, static_cast<int>(i), inbox);
    if (clear) zt = std::max(zt - kTouchdownSpeed * dt, floor_z - 0.05);
    ref.z() = zt;
  }
  return ref;
}

void FlightModes::touch_down(std::size_t i, bool landed) {
  if (mode_[i] == static_cast<std::uint8_t>(FlightMode::Landing) && landed) {
    mode_[i] = static_cast<std::uint8_t>(FlightMode::Disarmed);
    touchdown_z_[i] = std::nan("");
  }
}

}  // namespace derg::sim
