// The sampled-data and inflation conditions (docs/robustness.md §2, §3).
#include "core/governor/conditions.h"

#include "core/governor/governor_model.h"
#include "core/governor/governor_settings.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace derg::governor {

namespace {
double max_p11(const LyapFamily& f) { return std::max({f.P[0](0, 0), f.P[1](0, 0), f.P[2](0, 0)}); }
}  // namespace

double sampled_data_step_bound(const Model& m) {
  const double own = own_set_max(m.cfg);
  if (m.invariance) {
    // §3.4, the same arguments with the polygons: a step δ of v changes e by δ, hence every gauge
    // by at most δ·γ((1, 0)) (a gauge is a norm), i.e. a reach by ≤ c·δ with c the position
    // polygon's at-rest figure and the thrust bound G by ≤ r_T·δ (r_T the thrust polygon's).
    // Distance terms need h ≤ ℓ/(1 + c); terms κ(1 − (G/a)²) stay ≥ 0 while h ≤ ½·a/r_T.
    double c = 0.0, r_T = 0.0, r_P = 0.0;
    for (int l = 0; l < 2; ++l) {
      r_T = std::max(r_T, m.inv_thrust[l]->rest);
      r_P = std::max(r_P, m.inv_pos[l]->rest);
    }
    // The state's model-gap margin min(cap, γ·s) moves by ≤ γ·δ too (s moves by ≤ δ).
    c = r_P + m.gap_gamma;
    double h = m.cfg.dsm_length / (1.0 + c);
    h = std::min(h, 0.5 * (m.a_max - m.err_a) / r_T);
    // The own sphere's reach and the tube's capsule radius (§7 "Polygon capsule", a smallest
    // gauge over directions) move by ≤ r_P·δ as well.
    h = std::min(h, 0.5 * (own - m.err_p) / (r_P + m.gap_gamma));
    return h;
  }
  // Distance terms κ·(slack − reach)/ℓ: a step δ lowers the slack by ≤ δ and raises the reach
  // by ≤ c·δ; with δ ≤ h·(slack − reach)/ℓ the margin stays ≥ 0 while h ≤ ℓ/(1 + c).
  // With the state's model-gap margin the reach grows by ≤ (c + γ)·δ (robustness §5 "Cover").
  const double c_reach = std::sqrt(max_p11(m.pos_fam) * m.pos_fam.pinv11_max);
  const double c = c_reach + m.gap_gamma;
  double h = m.cfg.dsm_length / (1.0 + c);
  // Level-set terms κ·(Γ − V)/Γ: √V grows by ≤ √(max P₁₁)·δ with δ ≤ h·(Γ − V)/Γ; since
  // √(1 − μ) ≤ 1 − μ/2, V stays ≤ Γ while h ≤ ½·√(Γ / max P₁₁).
  h = std::min(h, 0.5 * std::sqrt(m.gamma_T / max_p11(m.thrust_fam)));
  const double gamma_own = m.cfg.protocol == Protocol::Spheres ? m.gamma_S : m.gamma_tube;
  if (m.gap_gamma == 0.0) {
    h = std::min(h, 0.5 * std::sqrt(gamma_own / max_p11(m.pos_fam)));
  } else {
    // Own term 1 − (R/S')² with R = reach + min(cap, γ·s): R grows by ≤ (c_own + γ)·δ and δ ≤
    // 2h(1 − R/S'), so R stays ≤ S' while h ≤ S'/(2(c_own + γ)), c_own the reach's c above; with
    // γ = 0 this is the line above.
    h = std::min(h, 0.5 * (own - m.err_p) / c);
  }
  return h;
}

double step_response_peak(const control::LeeGains& g) {
  auto peak = [](double kp, double kd) {
    const double zeta = kd / (2.0 * std::sqrt(kp));
    if (!(zeta < 1.0)) return 1.0;
    return 1.0 + std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
  };
  return std::max(peak(g.kp_xy, g.kd_xy), peak(g.kp_z, g.kd_z));
}

double least_neighbour_growth(const control::LeeGains& g) { return 1.5 * step_response_peak(g); }

Error check_conditions(const Model& m, double Ts) {
  std::ostringstream os;
  const double ts = std::clamp(Ts, 0.0, 0.02);
  const double h = ts * m.cfg.kappa * m.cfg.rho_max;
  const double h_max = sampled_data_step_bound(m);
  if (!(h <= h_max)) {
    os << "governor.kappa × governor.rho_max × Ts = " << m.cfg.kappa << " × " << m.cfg.rho_max << " × " << ts
       << " s = " << h << " m per step exceeds the sampled-data bound " << h_max
       << " m (set by governor.dsm_length and the level sets; lower kappa or rho_max, raise dsm_length or "
          "rates.control)";
  }
  if (m.cfg.protocol == Protocol::Tubes) {
    const double g_min = least_neighbour_growth(m.gains);
    if (!(m.cfg.neighbour_growth >= g_min)) {
      if (os.tellp() > 0) os << "; ";
      os << "governor.neighbour_growth = " << m.cfg.neighbour_growth << " is below the least value " << g_min
         << " the delay argument supports (1.5 × the position loop's step-response peak " << step_response_peak(m.gains)
         << ")";
    }
  }
  return Error{os.str()};
}

SettingSpan accepted_span(const GovernorConfig& g, const Setting& s, double lo, double hi, double tol,
                          const std::function<bool(const GovernorConfig&)>& accepts) {
  GovernorConfig c = g;
  const double x0 = std::clamp(s.get(g), lo, hi);
  auto ok = [&](double x) {
    s.set(c, x);
    return accepts(c);
  };
  if (!ok(x0)) return {lo, hi};
  // From the accepted x0 towards `end`: the last accepted value within tol of the first refused.
  auto edge = [&](double end) {
    if (ok(end)) return end;
    double in = x0, out = end;
    while (std::abs(out - in) > tol) {
      const double mid = 0.5 * (in + out);
      (ok(mid) ? in : out) = mid;
    }
    return in;
  };
  const SettingSpan span{edge(lo), edge(hi)};
  return span;
}

}  // namespace derg::governor
