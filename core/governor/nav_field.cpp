// Navigation field terms (docs/theory.md §2).
#include "core/governor/nav_field.h"

#include <algorithm>
#include <array>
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
  return nf_agent_circulation_dir_scaled(u, 1.0 / un);
}

bool nf_project(Vec3& rho, const Vec3* normals, int n) {
  if (n <= 0) return false;
  n = std::min(n, kMaxProjection);
  const double scale = std::max(1.0, rho.norm());
  const double tol = 1e-12 * scale;
  auto feasible = [&](const Vec3& c, const Vec3* u, int m) {
    for (int k = 0; k < m; ++k)
      if (c.dot(u[k]) < -tol) return false;
    return true;
  };
  // Unit normals (a zero normal constrains nothing).
  std::array<Vec3, kMaxProjection> u;
  int m = 0;
  for (int k = 0; k < n; ++k) {
    const double nn = normals[k].norm();
    if (nn > 1e-12) u[m++] = normals[k] / nn;
  }
  if (feasible(rho, u.data(), m)) return false;
  // The projection c onto the cone C = ∩_k {c·u_k ≥ 0} is the point where the KKT conditions hold:
  // c ∈ C and c − ρ = Σ λ_k u_k with λ_k ≥ 0 over the constraints active at c. In 3-D it lies on a
  // face (one active direction), on an edge (the line ⊥ two active normals; by Carathéodory two
  // suffice for the multipliers) or at the apex 0, so trying those in turn finds it exactly.
  // Faces: c = ρ − (ρ·u_k) u_k with λ_k = −ρ·u_k > 0.
  for (int k = 0; k < m; ++k) {
    const double s = rho.dot(u[k]);
    if (s >= 0.0) continue;
    const Vec3 c = rho - s * u[k];
    if (feasible(c, u.data(), m)) {
      rho = c;
      return true;
    }
  }
  // Edges: c = projection of ρ on the line along d = u_a × u_b; c − ρ = λ_a u_a + λ_b u_b.
  for (int a = 0; a < m; ++a)
    for (int b = a + 1; b < m; ++b) {
      const Vec3 d = u[a].cross(u[b]);
      const double dd = d.squaredNorm();
      if (dd < 1e-18) continue;  // parallel normals: a face, or opposite ones (no single edge)
      const Vec3 c = (rho.dot(d) / dd) * d;
      const Vec3 r = c - rho;
      // [1 g; g 1] [λ_a; λ_b] = [u_a·r; u_b·r], g = u_a·u_b, determinant 1 − g² = ‖d‖².
      const double g = u[a].dot(u[b]), ra = u[a].dot(r), rb = u[b].dot(r);
      const double la = (ra - g * rb) / dd, lb = (rb - g * ra) / dd;
      if (la < -tol || lb < -tol) continue;
      if (feasible(c, u.data(), m)) {
        rho = c;
        return true;
      }
    }
  // Apex: conflicting constraints (e.g. squeezed between a wall and a neighbour). ρ' = 0 keeps
  // every δ layer forward invariant.
  rho.setZero();
  return true;
}

}  // namespace derg::governor
