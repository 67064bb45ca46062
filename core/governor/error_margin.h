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

#include "core/common/types.h"
#include "core/governor/governor_config.h"

#include <cmath>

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
// the margin each needs. What a DSM term needs is not the whole gap but how far the full loop's
// positions, with v frozen, leave the set the term certifies for the linear loop (the reach along
// a wall's normal, the own ball, the broadcast capsule): the certified sets are conservative and
// absorb most of the gap. That excess grows with the error state x = (e, ė) at the certificate's
// start through the scale s(x) = √(Σᵢ eᵢ² + ėᵢ²/k_p,ᵢ) (gap_scale, non-increasing along the linear
// loop with v frozen):
//   μ_model(x) = floor + min(margin − floor, gamma · s(x)),
// which covers 1.5 × every frozen-reference window's excess measured, for every DSM. One cover per
// protocol: the sphere protocol's flights leave their sets by less (no thin capsule to leave).
struct ModelGapCover {
  double ref_speed_max;  // κ·ρ_max, the largest reference speed, m/s
  double motor_tau_max;  // first-order motor lag, s
  Protocol protocol;     // the exchange protocol the cover was measured with
  double margin;         // the largest μ_model, m
  double floor;          // μ_model at rest (s = 0), m
  double gamma;          // growth of μ_model with s(x), dimensionless
};
extern const ModelGapCover kModelGapCovers[];
extern const int kModelGapCoverCount;

// The first cover of `protocol` holding the reference speed u = κ·ρ_max (m/s) and motor lag
// motor_tau (s); nullptr when none does (outside every measured envelope).
const ModelGapCover* model_gap_cover(double ref_speed, double motor_tau, Protocol protocol);

// s(x) of the cover above for the error e = p − v, velocity ė and per-axis gains k_p.
inline double gap_scale(const Vec3& e, const Vec3& ed, const Vec3& kp) {
  return std::sqrt(e.squaredNorm() + ed.cwiseProduct(ed).cwiseQuotient(kp).sum());
}

}  // namespace derg::governor
