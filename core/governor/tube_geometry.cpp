// Segment geometry for the tube protocol (docs/theory.md §7).
#include "core/governor/tube_geometry.h"

#include <algorithm>
#include <cmath>

namespace derg::governor {

namespace {
constexpr double kTiny = 1e-12;  // squared length below which a segment is a point, m²
double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
}  // namespace

double closest_on_segment(const Vec3& a0, const Vec3& a1, const Vec3& x, Vec3* q) {
  const Vec3 u = a1 - a0;
  const double uu = u.squaredNorm();
  const double l = uu > kTiny ? clamp01(u.dot(x - a0) / uu) : 0.0;
  if (q) *q = a0 + l * u;
  return l;
}

SegmentPair closest_segments(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
  // f(s, t) = ‖r + s u − t w‖², r = a0 − b0: ∂f/∂s = 0 ⇒ a s − b t = −d; ∂f/∂t = 0 ⇒ b s − c t = −e.
  const Vec3 u = a1 - a0, w = b1 - b0, r = a0 - b0;
  const double a = u.squaredNorm(), b = u.dot(w), c = w.squaredNorm(), d = u.dot(r), e = w.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kTiny && c <= kTiny) {
    // Both points.
  } else if (a <= kTiny) {
    t = clamp01(e / c);  // A is a point: project it on B
  } else if (c <= kTiny) {
    s = clamp01(-d / a);  // B is a point: project it on A
  } else {
    const double den = a * c - b * b;  // ≥ 0, zero when parallel
    // Skew: unconstrained s from the normal equations, clamped; parallel: start at s = 0.
    s = den > 1e-12 * a * c ? clamp01((b * e - c * d) / den) : 0.0;
    // Best t for this s, then re-clamp s for the clamped t.
    t = (b * s + e) / c;
    if (t < 0.0) {
      t = 0.0;
      s = clamp01(-d / a);
    } else if (t > 1.0) {
      t = 1.0;
      s = clamp01((b - d) / a);
    }
  }
  SegmentPair out;
  out.s = s;
  out.t = t;
  out.qa = a0 + s * u;
  out.qb = b0 + t * w;
  out.dist = (out.qb - out.qa).norm();
  return out;
}

void TubeBuilder::start(const Vec3& v, const Vec3& p) {
  v_ = v;
  axis_ = p - v;
  const double l2 = axis_.squaredNorm();
  inv_len2_ = l2 > 1e-6 ? 1.0 / l2 : 0.0;
  if (inv_len2_ == 0.0) axis_.setZero();
  lmin_ = 0.0;
  lmax_ = inv_len2_ > 0.0 ? 1.0 : 0.0;
  radius_ = 0.0;
}

void TubeBuilder::add(const Vec3& x) {
  // §7 step 3: projection parameter λ on the axis, perpendicular distance to the infinite axis.
  const Vec3 rel = x - v_;
  const double l = rel.dot(axis_) * inv_len2_;
  lmin_ = std::min(lmin_, l);
  lmax_ = std::max(lmax_, l);
  radius_ = std::max(radius_, (rel - l * axis_).norm());
}

}  // namespace derg::governor
