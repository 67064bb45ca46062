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
  const double h = std::hypot(u.x(), u.y());
  if (h < 1e-9) return Vec3::Zero();
  return Vec3(-u.y() / h, u.x() / h, 0.0);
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
