// Quadratic Lyapunov functions of the translational loop and their closed-form thresholds
// (docs/theory.md §3.1–§3.3).
//
// State x = (e, ė) per axis with e = p − v, ė = ṗ (v frozen); axes x, y use the xy gains, z the
// z gains. V(x) = Σ_axis [e_a ė_a] P_a [e_a ė_a]ᵀ with one 2x2 P_a per axis (block diagonal).
// For a linear form ℓ(x) = Σ_a c_aᵀ x_a:   max_{V ≤ Γ} ℓ = √(Γ · Σ_a c_aᵀ P_a⁻¹ c_a)        (§3.2)
// hence Γ = margin² / Σ_a c_aᵀ P_a⁻¹ c_a is the largest level set inside ℓ ≤ margin [S:ERG Toolbox].
// For the Euclidean norm of a block-wise linear map, max_{V≤Γ} ‖(c_aᵀx_a)_a‖² = Γ·max_a c_aᵀP_a⁻¹c_a [I].
#pragma once

#include "core/common/types.h"

#include <Eigen/Core>
#include <array>

namespace derg::governor {

// One quadratic Lyapunov function: a 2x2 P per axis (x, y, z) and cached inverses.
struct LyapFamily {
  std::array<Eigen::Matrix2d, 3> P;     // per axis
  std::array<Eigen::Matrix2d, 3> Pinv;  // per axis
  // Σ-form helpers for the position part: [P_a⁻¹]₁₁ per axis and its maximum.
  Vec3 pinv11 = Vec3::Ones();
  double pinv11_max = 1.0;

  void set(const Eigen::Matrix2d& Pxy, const Eigen::Matrix2d& Pz);
  // V(e, ė) (§3.1).
  double value(const Vec3& e, const Vec3& ed) const;
  // max of nᵀe over the level set {V ≤ Vx}: √(Vx · Σ_a n_a² [P_a⁻¹]₁₁)  (§3.2, wall row).
  double reach_dir(double Vx, const Vec3& n) const;
  // max of ‖e‖ over {V ≤ Vx}: √(Vx · max_a [P_a⁻¹]₁₁)  (§3.2, sphere row).
  double reach_ball(double Vx) const;
  // max_a c_aᵀ P_a⁻¹ c_a for c_a = (k_p,a, k_d,a): the thrust denominator (§3.2, thrust row).
  double thrust_denominator(const Vec3& kp, const Vec3& kd) const;
  // P restricted to the slice e = s·dir, ė = w·dir: Σ_a dir_a² P_a (phase-plane inset).
  Eigen::Matrix2d along(const Vec3& dir) const;
};

// Γ of the thrust interval: V ≤ Γ ⇒ ‖K_p e + K_d ė‖ ≤ a_max (§3.2 thrust rows).
inline double gamma_thrust(const LyapFamily& f, const Vec3& kp, const Vec3& kd, double a_max) {
  return a_max * a_max / f.thrust_denominator(kp, kd);
}
// Γ of the ball ‖e‖ ≤ S (§3.2 sphere row).
inline double gamma_ball(const LyapFamily& f, double S) { return S * S / f.pinv11_max; }
// Γ of a half-space nᵀe ≥ −slack (§3.2 wall row); 0 when the slack is negative (§11 item 6).
inline double gamma_plane(const LyapFamily& f, const Vec3& n, double slack) {
  if (slack <= 0.0) return 0.0;
  return slack * slack / (n.cwiseAbs2().dot(f.pinv11));
}

}  // namespace derg::governor
