// Optimally aligned Lyapunov matrix by a 1-D convex search (docs/theory.md §3.3; method in the header).
#include "core/governor/optimal_p.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>

namespace derg::governor {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Largest feasible c for P = [[1, b], [b, c]] (upper root of det M(c) = 0), or NaN if none.
double c_upper(double k, double d, double mu, double b) {
  const double m11 = mu - 2.0 * k * b;
  if (!(m11 < 0.0)) return std::nan("");
  const double alpha = 1.0 + (mu - d) * b;
  const double B = 2.0 * alpha * k + m11 * (mu - 2.0 * d);
  const double C = 2.0 * b * m11 - alpha * alpha;
  const double disc = B * B + 4.0 * k * k * C;
  if (disc < 0.0) return std::nan("");
  return (B + std::sqrt(disc)) / (2.0 * k * k);
}

// g(b) = min over feasible c of wᵀP⁻¹w, +inf when infeasible.
double g_of_b(double k, double d, double mu, const Eigen::Vector2d& w, double b, double* c_out) {
  const double c = c_upper(k, d, mu, b);
  if (!(c - b * b > 1e-12)) return kInf;
  if (c_out) *c_out = c;
  const double r = w[1] - b * w[0];
  return w[0] * w[0] + r * r / (c - b * b);
}

}  // namespace

Eigen::Matrix2d traditional_p(double kp, double kd, double eps) {
  Eigen::Matrix2d P;
  P << kp + eps * kd * kd, eps * kd, eps * kd, 1.0;
  return 0.5 * P;
}

double p_merit(const Eigen::Matrix2d& P, const Eigen::Vector2d& w) { return P(0, 0) * w.dot(P.inverse() * w); }

double lyapunov_residual(double kp, double kd, const Eigen::Matrix2d& P, double mu) {
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -kp, -kd;
  const Eigen::Matrix2d M = A.transpose() * P + P * A + mu * P;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (M + M.transpose()));
  return es.eigenvalues().maxCoeff();
}

OptimalP optimal_p(double kp, double kd, const Eigen::Vector2d& w, double mu) {
  OptimalP out;
  if (!(kp > 0.0 && kd > 0.0 && mu >= 0.0 && w.allFinite() && w.norm() > 0.0)) return out;
  // Log-spaced scan of b above μ/(2k_p) (M₁₁ < 0) to bracket the convex minimum.
  const double b0 = mu / (2.0 * kp);
  constexpr int kScan = 600;
  double best = kInf;
  int ibest = -1;
  auto b_at = [&](int i) { return b0 + 1e-7 * std::pow(1e10, static_cast<double>(i) / (kScan - 1)); };
  for (int i = 0; i < kScan; ++i) {
    const double g = g_of_b(kp, kd, mu, w, b_at(i), nullptr);
    if (g < best) {
      best = g;
      ibest = i;
    }
  }
  if (ibest < 0) return out;
  // Golden-section refinement on the bracket around the best grid point.
  double lo = ibest > 0 ? b_at(ibest - 1) : b0 + 1e-12, hi = ibest + 1 < kScan ? b_at(ibest + 1) : b_at(ibest);
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
  double g1 = g_of_b(kp, kd, mu, w, x1, nullptr), g2 = g_of_b(kp, kd, mu, w, x2, nullptr);
  for (int it = 0; it < 200 && hi - lo > 1e-14 * (1.0 + std::abs(hi)); ++it) {
    if (g1 <= g2) {
      hi = x2;
      x2 = x1;
      g2 = g1;
      x1 = hi - phi * (hi - lo);
      g1 = g_of_b(kp, kd, mu, w, x1, nullptr);
    } else {
      lo = x1;
      x1 = x2;
      g1 = g2;
      x2 = lo + phi * (hi - lo);
      g2 = g_of_b(kp, kd, mu, w, x2, nullptr);
    }
  }
  double b = (g1 <= g2) ? x1 : x2, c = 0.0;
  double g = g_of_b(kp, kd, mu, w, b, &c);
  if (!(g <= best)) {  // keep the grid point if refinement did not improve
    b = b_at(ibest);
    g = g_of_b(kp, kd, mu, w, b, &c);
  }
  if (!std::isfinite(g)) return out;
  out.P << 1.0, b, b, c;
  out.merit = g;
  out.ok = true;
  return out;
}

}  // namespace derg::governor
