// Margins for a bounded measurement error: see error_margin.h and docs/robustness.md §4.
#include "core/governor/error_margin.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <iterator>

namespace derg::governor {

ErrorMargins error_margins(double kp, double kd, double eps_p, double eps_v) {
  ErrorMargins out;
  if (!(eps_p > 0.0 || eps_v > 0.0)) return out;
  // Φ(t) = e^{At} for A = [[0, 1], [−kp, −kd]], stepped by E = e^{Ah} from its 12-term Taylor
  // series (‖A‖h ≤ 0.01: truncation far below rounding).
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -kp, -kd;
  // The horizon covers 40 time constants of the slower mode.
  const double norm = std::max(1.0, A.cwiseAbs().rowwise().sum().maxCoeff());
  const double h = 0.01 / norm;
  const double re = 0.5 * kd;  // decay rate of the slower mode is ≥ min(kd/2, kp/kd)
  const double rate = std::min(re, kp / kd);
  const double T = 40.0 / std::max(rate, 1e-6);
  Eigen::Matrix2d E = Eigen::Matrix2d::Identity(), term = Eigen::Matrix2d::Identity();
  for (int k = 1; k <= 12; ++k) {
    term = term * A * (h / k);
    E += term;
  }
  Eigen::Matrix2d Phi = Eigen::Matrix2d::Identity();
  const Eigen::RowVector2d kv(kp, kd);
  double sup_p = 0.0, sup_a = 0.0, l1_p = 0.0, l1_a = 0.0;
  const long steps = static_cast<long>(std::ceil(T / h));
  // Trapezoidal integration of |Φ₁₂| and |kΦ B| (B = e₂), running sups of the initial-error terms.
  double prev_p = 0.0, prev_a = 0.0;
  for (long s = 0; s <= steps; ++s) {
    const double fp = std::abs(Phi(0, 0)) * eps_p + std::abs(Phi(0, 1)) * eps_v;
    const Eigen::RowVector2d kPhi = kv * Phi;
    const double fa = std::abs(kPhi(0)) * eps_p + std::abs(kPhi(1)) * eps_v;
    sup_p = std::max(sup_p, fp);
    sup_a = std::max(sup_a, fa);
    const double gp = std::abs(Phi(0, 1)), ga = std::abs(kPhi(1));
    if (s > 0) {
      l1_p += 0.5 * h * (gp + prev_p);
      l1_a += 0.5 * h * (ga + prev_a);
    }
    prev_p = gp;
    prev_a = ga;
    Phi = E * Phi;
  }
  const double w = kp * eps_p + kd * eps_v;
  // The trapezoid rule and the sampled sup undershoot by O(h²) and O(h·‖A‖): 1 % covers both.
  out.position = 1.01 * (sup_p + l1_p * w);
  out.acceleration = 1.01 * (sup_a + l1_a * w + w);
  return out;
}

// Measured by tests/sim/test_model_gap.cpp (`ModelGap.WithinTheEnvelopeTheGapIsBoundedAndNothingIsFlagged`,
// lines `[model-gap]`), table in docs/robustness.md §5.
const ModelGapCover kModelGapCovers[] = {
    {2.25, 0.05, Protocol::Spheres, 0.0075, 0.002, 0.03},
    {2.25, 0.05, Protocol::Tubes, 0.02, 0.002, 0.065},
};
const int kModelGapCoverCount = static_cast<int>(std::size(kModelGapCovers));

const ModelGapCover* model_gap_cover(double ref_speed, double motor_tau, Protocol protocol) {
  for (const ModelGapCover& c : kModelGapCovers)
    if (c.protocol == protocol && ref_speed <= c.ref_speed_max * (1.0 + 1e-12) &&
        motor_tau <= c.motor_tau_max * (1.0 + 1e-12))
      return &c;
  return nullptr;
}

}  // namespace derg::governor
