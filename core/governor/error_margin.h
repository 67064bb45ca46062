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

// Bound on the trajectory DSM's prediction error (docs/robustness.md §6): the prediction holds the
// controller's command for pred_dt (s) where the real loop updates it every control period; over
// the envelope of docs/robustness.md §5 its positions stayed within 0.17 m/s · pred_dt of the real
// loop's (pred_dt 5, 10, 20 ms). The bound is twice that rate: kPredErrorRate · pred_dt, m.
inline constexpr double kPredErrorRate = 0.4;  // m/s
inline double prediction_error_bound(double pred_dt) { return kPredErrorRate * pred_dt; }

// The model gap's cover (docs/robustness.md §5): the envelopes over which the full closed loop
// (Lee controller, rigid body, motor lag) was measured against the linear model with
// sim::measure_model_gap, for the Crazyflie parameters and gains of docs/theory.md §4.2, §9, and
// the margin μ_model each needs (1.5 × the worst frozen-reference gap, at least the worst
// moving-reference gap, rounded up to 5 mm). Ordered by growing margin.
struct ModelGapCover {
  double ref_speed_max;  // κ·ρ_max, the largest reference speed, m/s
  double motor_tau_max;  // first-order motor lag, s
  double margin;         // μ_model, m
};
extern const ModelGapCover kModelGapCovers[];
extern const int kModelGapCoverCount;

// The margin of the first cover holding the reference speed u = κ·ρ_max (m/s) and motor lag
// motor_tau (s); negative when none does (outside every measured envelope).
double model_gap_margin(double ref_speed, double motor_tau);

}  // namespace derg::governor
