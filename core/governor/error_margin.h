// Margins for a bounded measurement error (docs/robustness.md §4).
//
// The governor, the controller and the broadcasts all use the measured state x̃ = x + n with
// ‖n_p‖ ≤ ε_p, ‖n_v‖ ≤ ε_v. Every DSM term certifies the noise-free prediction from x̃ with v
// frozen. Per axis the translational loop is ë = −k_p(e + n_p) − k_d(ė + n_v), so the true error
// state deviates from that prediction by d with ḋ = A d + B w, d(0) = −n(0),
// w = −(k_p n_p + k_d n_v), ‖w‖ ≤ w̄ = k_p ε_p + k_d ε_v. With Φ = e^{At}:
//   position:     ‖d_p(t)‖ ≤ sup_t (|Φ₁₁| ε_p + |Φ₁₂| ε_v) + ∫₀^∞ |Φ₁₂| · w̄              = μ_p
//   acceleration: the commanded k·x̃ differs from the prediction's by
//                 ≤ sup_t (|kΦ e₁| ε_p + |kΦ e₂| ε_v) + ∫₀^∞ |kΦ B| · w̄ + w̄            = μ_a
// with k = (k_p, k_d). The governor tightens every position constraint by μ_p and the thrust
// budget by μ_a.
#pragma once

namespace derg::governor {

struct ErrorMargins {
  double position = 0.0;      // μ_p, m
  double acceleration = 0.0;  // μ_a, m/s²
};

// For one axis with gains kp > 0, kd > 0 (s⁻², s⁻¹) and error bounds eps_p (m), eps_v (m/s).
// Zero bounds give zero margins exactly.
ErrorMargins error_margins(double kp, double kd, double eps_p, double eps_v);

}  // namespace derg::governor
