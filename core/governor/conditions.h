// Conditions the governor's certificate needs beyond its continuous-time derivation
// (docs/robustness.md §2, §3): the sampled-data step and the inflation of delayed tubes.
// make_model() calls check_conditions(); the bounds are exposed for tests and the GUI.
#pragma once

#include "core/common/error.h"
#include "core/control/lee_controller.h"

#include <functional>
#include <string>

namespace derg::governor {

class Model;

// Largest reference step per period h = Ts·κ·ρ_max, m, for which one update keeps every DSM
// margin non-negative (docs/robustness.md §2): min of dsm_length / (1 + c) for the distance terms
// (walls, obstacles), ½·√(Γ/max P₁₁) for the thrust and own-set level sets, with
// c = √(max P₁₁ · max [P⁻¹]₁₁) of the position-aligned P.
double sampled_data_step_bound(const Model& m);
// Peak of the unit step response of one axis of the position loop, k_p / (s² + k_d s + k_p),
// largest over the xy and z gains: 1 + exp(−πζ/√(1 − ζ²)) for ζ = k_d / (2√k_p) < 1, else 1.
double step_response_peak(const control::LeeGains& g);
// Least neighbour_growth the delay argument supports (docs/robustness.md §3): 1.5 × the step
// response peak (about 1.54 for the default gains).
double least_neighbour_growth(const control::LeeGains& g);
// Both conditions for the governor period Ts (capped at 0.02 s as in the update, s). No error
// when they hold, else messages naming the fields, the bound and the value.
Error check_conditions(const Model& m, double Ts);

struct GovernorConfig;
struct Setting;

// The interval [lo', hi'] ⊆ [lo, hi] around the current value of the number setting `s` in `g`
// on which `accepts` holds, every other setting as in g: found by bisection to `tol` from the
// current value towards each end (the accepted values along one setting form an interval: the
// conditions above, the cross-field bounds and the error margins are each monotone in every
// setting). The GUI limits each slider to it, so no slider reaches a refused configuration
// (docs/robustness.md §2). When the current value itself is refused: {lo, hi} unchanged.
struct SettingSpan {
  double lo = 0.0, hi = 0.0;
};
SettingSpan accepted_span(const GovernorConfig& g, const Setting& s, double lo, double hi, double tol,
                          const std::function<bool(const GovernorConfig&)>& accepts);

}  // namespace derg::governor
