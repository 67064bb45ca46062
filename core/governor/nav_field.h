// Navigation field ρ(r, v) terms (docs/theory.md §2).
#pragma once

#include "core/common/types.h"

#include <algorithm>
#include <cmath>

namespace derg::governor {

// §2.1: (r − v)/max(‖r − v‖, η): unit norm outside the η ball, linear (r − v)/η inside.
Vec3 nf_attraction(const Vec3& r, const Vec3& v, double eta);

// §2.2 ramp: max((ζ − slack)/(ζ − δ), 0): 0 beyond ζ, 1 at slack δ, > 1 inside the δ layer.
inline double nf_ramp(double slack, double zeta, double delta) {
  const double m = (zeta - slack) / (zeta - delta);
  return m > 0.0 ? m : 0.0;
}
// The same with inv_width = 1/(ζ − δ) precomputed (no division per call).
inline double nf_ramp_inv(double slack, double zeta, double inv_width) {
  const double m = (zeta - slack) * inv_width;
  return m > 0.0 ? m : 0.0;
}

// §2.3/§2.4 circulation direction: the unit vector u (pointing away from the obstacle or
// neighbour) rotated by +90° about z, i.e. (−u_y, u_x, 0)/‖u_xy‖: every agent turns the same
// way (counter-clockwise seen from above) around every obstacle and neighbour (roundabout).
// Returns zero when u has no horizontal part.
Vec3 nf_circulation_dir(const Vec3& u);
// §2.4 agent circulation for any pair geometry [I]. §2.4's (u_y, −u_x, 0) vanishes when one
// neighbour is straight above the other, and a column of agents swapping heights then sits in a
// limit cycle (§11 item 7). Close to vertical (|u_z| from kPoleBlend0 to kPoleBlend1) the
// direction blends into the unit u × a with the fixed horizontal axis a = (1, 1, 0)/√2, which is
// horizontal at the pole: stacked agents slide apart sideways. Odd in u (the pair turns in
// opposite senses, like a roundabout), equal to nf_circulation_dir(u) for |u_z| ≤ kPoleBlend0,
// norm ≤ 1; as for any tangent field on the sphere it has zeros, here only inside the blend band
// on the diagonal azimuth (u_x = u_y, u_z of the opposite sign).
inline constexpr double kPoleBlend0 = 0.80;  // |u_z| where the blend starts (53° elevation), 1
inline constexpr double kPoleBlend1 = 0.95;  // |u_z| where u × a takes over (72° elevation), 1
Vec3 nf_agent_circulation_dir(const Vec3& u);
// The same given inv_norm = 1/‖u‖ (u ≠ 0), without normalising u. Inline: the governor calls it
// for every neighbour, and everything but the elevation is scale-free, so its square roots run
// alongside the caller's 1/‖u‖ instead of after it.
inline Vec3 nf_agent_circulation_dir_scaled(const Vec3& u, double inv_norm) {
  const double uz = std::abs(u.z()) * inv_norm;
  const double h2 = u.x() * u.x() + u.y() * u.y();
  // ‖u_xy‖ < 1e-9 ‖u‖: no horizontal part.
  const Vec3 t_xy =
      h2 * inv_norm * inv_norm < 1e-18 ? Vec3::Zero() : Vec3(Vec3(-u.y(), u.x(), 0.0) * (1.0 / std::sqrt(h2)));
  if (uz <= kPoleBlend0) return t_xy;
  const Vec3 a(M_SQRT1_2, M_SQRT1_2, 0.0);
  Vec3 t_pole = u.cross(a);
  t_pole *= 1.0 / t_pole.norm();  // ‖u × a‖ ≥ kPoleBlend0 ‖u‖ > 0 here: a is horizontal
  const double x = std::min(1.0, (uz - kPoleBlend0) / (kPoleBlend1 - kPoleBlend0));
  const double lam = x * x * (3.0 - 2.0 * x);  // smoothstep: continuous direction field
  return (1.0 - lam) * t_xy + lam * t_pole;
}

// §2.6 sliding agent field: the largest factor by which the attraction, once its parts into the
// neighbours are removed, is scaled back to its own magnitude.
inline constexpr double kSlideGain = 10.0;

// Up to this many half-spaces take part in the δ-boundary projection.
inline constexpr int kMaxProjection = 64;

// §2.5 generalised to several active constraints at once: replaces ρ by its Euclidean projection
// onto the cone {ρ·n_k ≥ 0} (n_k the normals of the constraints whose slack is inside their δ
// layer, pointing into free space; need not be unit), i.e. the admissible field closest to ρ,
// found exactly (faces, edges, apex; at most the first kMaxProjection normals). When the
// constraints conflict the cone is {0} and ρ' = 0, which keeps every δ layer forward invariant.
// Returns true if ρ was changed.
bool nf_project(Vec3& rho, const Vec3* normals, int n);

}  // namespace derg::governor
