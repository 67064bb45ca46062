// Navigation field terms (erg-theory.md §2).
#include "core/governor/nav_field.h"

#include <algorithm>
#include <cmath>

namespace derg::governor {

Vec3 nf_attraction(const Vec3& r, const Vec3& v, double eta) {
  const Vec3 d = r - v;
  return d / std::max(d.norm(), eta);
}

Vec3 nf_circulation_dir(const Vec3& u) {
  const double h = std::sqrt(u.x() * u.x() + u.y() * u.y());  // hypot is several times slower
  if (h < 1e-9) return Vec3::Zero();
  return Vec3(-u.y() / h, u.x() / h, 0.0);
}

Vec3 nf_agent_circulation_dir(const Vec3& u) {
  const double un = u.norm();
  if (un < 1e-12) return Vec3::Zero();
  const double uz = std::abs(u.z()) / un;
  const Vec3 t_xy = nf_circulation_dir(u);
  if (uz <= kPoleBlend0) return t_xy;
  const Vec3 a(M_SQRT1_2, M_SQRT1_2, 0.0);
  Vec3 t_pole = u.cross(a);
  t_pole /= t_pole.norm();  // ‖u × a‖ ≥ ‖u‖·kPoleBlend0 > 0 here: a is horizontal
  const double x = std::min(1.0, (uz - kPoleBlend0) / (kPoleBlend1 - kPoleBlend0));
  const double lam = x * x * (3.0 - 2.0 * x);  // smoothstep: continuous direction field
  return (1.0 - lam) * t_xy + lam * t_pole;
}

bool nf_project(Vec3& rho, const Vec3* normals, int n) {
  if (n <= 0) return false;
  const Vec3 rho0 = rho;
  auto violated = [&](double tol) {
    for (int k = 0; k < n; ++k)
      if (rho.dot(normals[k]) < -tol) return true;
    return false;
  };
  if (!violated(0.0)) return false;
  // Cyclic projections converge to a point of the convex cone ∩_k {ρ·n_k ≥ 0}.
  for (int sweep = 0; sweep < 30 && violated(1e-12); ++sweep)
    for (int k = 0; k < n; ++k) {
      const double s = rho.dot(normals[k]);
      if (s < 0.0) rho -= (s / normals[k].squaredNorm()) * normals[k];
    }
  // Conflict (e.g. squeezed between a wall and a neighbour): stop rather than press inwards.
  if (violated(1e-9)) rho.setZero();
  return rho != rho0;
}

}  // namespace derg::governor
