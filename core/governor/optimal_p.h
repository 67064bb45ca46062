// Optimally aligned quadratic Lyapunov function of one PD axis (docs/theory.md §3.3).
//
// Per axis the translational error x = (e, ė) follows ẋ = A x, A = [[0, 1], [−k_p, −k_d]]
// (§3.2, §4.3). For a constraint whose active part is |wᵀx| ≤ m (thrust: w = (k_p, k_d);
// position: w = (1, 0)) the largest invariant level set {xᵀPx ≤ Γ} inside it has
// Γ = m²/(wᵀP⁻¹w). Normalising P₁₁ = 1 (so the at-rest reach is √Γ), the optimum is
//
//   minimise  wᵀP⁻¹w   subject to  P ≻ 0,  P₁₁ = 1,  AᵀP + PA ⪯ −μP          (§3.3)
//
// Solution method [I] (derived here, no SDP solver needed): write P = [[1, b], [b, c]].
//   M = AᵀP + PA + μP:  M₁₁ = μ − 2k_p b,  M₁₂ = 1 + (μ − k_d) b − k_p c,  M₂₂ = 2b + (μ − 2k_d) c.
//   M ⪯ 0  ⇔  M₁₁ ≤ 0 and det M ≥ 0 (then M₂₂ ≤ 0). det M is a concave quadratic in c
//   (leading coefficient −k_p²), so for fixed b the feasible c form an interval [c_lo, c_hi].
//   wᵀP⁻¹w = w₁² + (w₂ − b w₁)²/(c − b²) decreases in c, so the best c is c_hi(b).
//   g(b) = w₁² + (w₂ − b w₁)²/(c_hi(b) − b²) is convex in b (partial minimisation of the jointly
//   convex matrix-fractional function over a convex LMI set): a log-spaced scan brackets the
//   minimum, golden-section search refines it. At the optimum det M = 0, i.e. AᵀP + PA = −μP − N
//   with N ⪰ 0 rank-deficient: V̇ ≤ −μV holds exactly.
// The infimum over all Lyapunov P is w₁² (P₁₁·wᵀP⁻¹w ≥ w₁²), reached only for μ → 0.
#pragma once

#include <Eigen/Core>

namespace derg::governor {

struct OptimalP {
  Eigen::Matrix2d P = Eigen::Matrix2d::Identity();  // optimal P, P₁₁ = 1
  double merit = 0.0;  // figure of merit P₁₁ · wᵀP⁻¹w (smaller is better; infimum w₁²)
  bool ok = false;     // a feasible P exists for these gains and μ
};

// Optimal P for gains (kp, kd) (per unit mass), constraint row w and decay μ ≥ 0.
OptimalP optimal_p(double kp, double kd, const Eigen::Vector2d& w, double mu);

// Traditional P of §3.2: ½ [[k_p + ε k_d², ε k_d], [ε k_d, 1]].
Eigen::Matrix2d traditional_p(double kp, double kd, double eps);

// Figure of merit P₁₁ · wᵀP⁻¹w of any P (§3.3).
double p_merit(const Eigen::Matrix2d& P, const Eigen::Vector2d& w);

// Largest real part of the eigenvalues of AᵀP + PA + μP (negative: strict Lyapunov with decay μ).
double lyapunov_residual(double kp, double kd, const Eigen::Matrix2d& P, double mu);

}  // namespace derg::governor
