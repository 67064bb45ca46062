// Quadratic Lyapunov functions of the translational loop (docs/theory.md §3.1–§3.3).
#include "core/governor/dsm_lyapunov.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace derg::governor {

void LyapFamily::set(const Eigen::Matrix2d& Pxy, const Eigen::Matrix2d& Pz) {
  P = {Pxy, Pxy, Pz};
  for (int a = 0; a < 3; ++a) {
    Pinv[a] = P[a].inverse();
    pinv11[a] = Pinv[a](0, 0);
  }
  pinv11_max = pinv11.maxCoeff();
}

double LyapFamily::value(const Vec3& e, const Vec3& ed) const {
  double V = 0.0;
  for (int a = 0; a < 3; ++a)
    V += P[a](0, 0) * e[a] * e[a] + 2.0 * P[a](0, 1) * e[a] * ed[a] + P[a](1, 1) * ed[a] * ed[a];
  return V;
}

double LyapFamily::reach_dir(double Vx, const Vec3& n) const {
  return std::sqrt(std::max(Vx, 0.0) * n.cwiseAbs2().dot(pinv11));
}

double LyapFamily::reach_ball(double Vx) const { return std::sqrt(std::max(Vx, 0.0) * pinv11_max); }

double LyapFamily::thrust_denominator(const Vec3& kp, const Vec3& kd) const {
  double m = 0.0;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector2d c(kp[a], kd[a]);
    m = std::max(m, c.dot(Pinv[a] * c));
  }
  return m;
}

Eigen::Matrix2d LyapFamily::along(const Vec3& dir) const {
  Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
  for (int a = 0; a < 3; ++a) M += dir[a] * dir[a] * P[a];
  return M;
}

}  // namespace derg::governor
