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

namespace {
// Sets a sphere message around the middle of [a, b] holding the capsule of radius r, its radius
// capped at S (a sphere neighbour's object is its reference m.v).
void as_sphere(const Vec3& a, const Vec3& b, double r, double S, governor::Message& m) {
  m.v = m.p0 = m.p1 = 0.5 * (a + b);
  m.radius = std::min(S, 0.5 * (b - a).norm() + r);
}
}  // namespace

void fall_message(const model::QuadState& x, const model::VehicleParams& prm, double floor_z,
                  const governor::GovernorConfig& g, governor::Message& m) {
  const bool spheres = g.protocol == governor::Protocol::Spheres;
  m.p = x.p;
  if (x.landed) {
    m.v = m.p0 = m.p1 = x.p;
    m.radius = spheres ? g.sphere_radius : g.error_position;
    return;
  }
  // Extra speed, any direction, from the thrust still decaying with the motor lag.
  const double dv = prm.motor_tau > 0.0 ? x.f.sum() / prm.mass * prm.motor_tau : 0.0;
  const double gz = prm.gravity, h = std::max(0.0, x.p.z() - floor_z);
  const double vz = x.v.z() + dv + g.error_velocity;
  const double T = (vz + std::sqrt(vz * vz + 2.0 * gz * (h + g.error_position))) / gz;  // time to the floor, s
  auto at = [&](double t) {
    Vec3 p = x.p + x.v * t;
    p.z() = std::max(floor_z, p.z() - 0.5 * gz * t * t);
    return p;
  };
  const Vec3 a = x.p, b = at(T);
  // Largest distance of the ballistic path from the chord [a, b], sampled finely (the path is a
  // parabola; 32 samples of a curve of length ≤ a few metres miss at most millimetres, covered
  // by the 1 cm added).
  double dev = 0.0;
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  for (int k = 1; k < 32; ++k) {
    const Vec3 p = at(T * k / 32.0);
    const double s = l2 > 1e-18 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    dev = std::max(dev, (p - (a + s * ab)).norm());
  }
  const double r = dev + 0.01 + (dv + g.error_velocity) * T + g.error_position;
  if (spheres) return as_sphere(a, b, r, g.sphere_radius, m);
  m.v = x.p;
  m.p0 = a;
  m.p1 = b;
  m.radius = r;
}

void touchdown_message(double floor_z, const governor::GovernorConfig& g, governor::Message& m) {
  const Eigen::Vector2d c = m.v.head<2>();
  double top = std::max({m.p0.z(), m.p1.z(), m.p.z(), m.v.z()});
  double off = 0.0;  // horizontal distance of the object's points from the column
  for (const Vec3* q : {&m.p0, &m.p1, &m.p, &m.v}) off = std::max(off, (q->head<2>() - c).norm());
  const double r = std::max(0.0, m.radius) + off;
  const Vec3 a(c.x(), c.y(), top), b(c.x(), c.y(), floor_z);
  if (g.protocol == governor::Protocol::Spheres) {
    // Spheres broadcast S (or the adaptive radius) around v: keep the larger of the two objects.
    const double need = 0.5 * (top - floor_z) + r;
    if (need > std::max(0.0, m.radius)) as_sphere(a, b, r, g.sphere_radius, m);
    return;
  }
  m.p0 = a;
  m.p1 = b;
  m.radius = r;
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
