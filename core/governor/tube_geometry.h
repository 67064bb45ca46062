// Segment geometry for the tube protocol (docs/theory.md §7 steps 2, 3, 5).
#pragma once

#include "core/common/types.h"

namespace derg::governor {

struct SegmentPair {
  Vec3 qa = Vec3::Zero();  // closest point on segment A, m
  Vec3 qb = Vec3::Zero();  // closest point on segment B, m
  double s = 0.0;          // parameter of qa on A in [0, 1]
  double t = 0.0;          // parameter of qb on B in [0, 1]
  double dist = 0.0;       // ‖qb − qa‖, m
};

// Closest points of segments [a0, a1] and [b0, b1]. Handles points (zero-length segments),
// parallel segments (a deterministic closest pair among the minimisers) and skew segments.
// Minimises ‖a0 + s·u − b0 − t·w‖² over s, t ∈ [0, 1] (§7 step 5): for the unconstrained
// minimiser solve the 2x2 normal equations; on the boundary, fix one parameter at the clamped
// value and minimise the other in closed form, then re-clamp.
SegmentPair closest_segments(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1);

// Closest point of segment [a0, a1] to x; returns the parameter λ ∈ [0, 1].
double closest_on_segment(const Vec3& a0, const Vec3& a1, const Vec3& x, Vec3* q = nullptr);

// Adaptive tube around the axis [v, p] (§7 step 3): feed predicted positions, then read the
// tube {x : dist(x, [p0, p1]) ≤ radius} that contains all of them.
class TubeBuilder {
 public:
  // Axis from v to p; a shorter axis than 1 mm is treated as the point v.
  void start(const Vec3& v, const Vec3& p);
  void add(const Vec3& x);
  // Enlarges the radius to at least r (e.g. the terminal level-ball radius).
  void inflate_to(double r) { radius_ = radius_ > r ? radius_ : r; }
  Vec3 p0() const { return v_ + lmin_ * axis_; }
  Vec3 p1() const { return v_ + lmax_ * axis_; }
  double radius() const { return radius_; }

 private:
  Vec3 v_ = Vec3::Zero(), axis_ = Vec3::Zero();
  double inv_len2_ = 0.0;           // 1/‖axis‖² (0: degenerate axis)
  double lmin_ = 0.0, lmax_ = 1.0;  // extent of the axis covered by projections (p0 = λ_min, p1 = λ_max)
  double radius_ = 0.0;             // max perpendicular distance, m
};

}  // namespace derg::governor
