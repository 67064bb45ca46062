// Invariant polygons of the PD translational loop, found offline by a small nonlinear program
// (docs/theory.md §3.4).
//
// Per axis the error x = (e, ė) follows ẋ = A x, A = [[0, 1], [−k_p, −k_d]] (§3.2). A centrally
// symmetric convex polygon Π = {y : |f_jᵀy| ≤ 1, j < N} with vertices ±x_j (counter-clockwise,
// x_j between facets j−1 and j) is λ-contractive, i.e. its gauge γ(y) = max_j |f_jᵀy| obeys
// D⁺γ ≤ −λγ along the loop, iff at every vertex the flow points into both adjacent facets
// (Nagumo's condition; on a polygon with a linear field the vertex conditions are also
// sufficient, the facet condition being linear along the facet):
//
//   f_{j−1}ᵀ(A + λI) x_j ≤ 0   and   f_jᵀ(A + λI) x_j ≤ 0        for every vertex j.
//
// The support function is exact at the vertices, h(c) = max_j |cᵀx_j|, so with the polygon
// scaled to h(c) = 1 the future values of cᵀx stay in [−γ(x₀), γ(x₀)].
//
// The NLP (`solve_invariant_polygon`, NLopt SLSQP): vertices x_j = r_j·b(θ_j) on rays through
// the boundary points b(θ_j) of the seed ellipse {yᵀPy ≤ 1/(cᵀP⁻¹c)} (the optimally aligned
// level set touching |cᵀy| = 1, §3.3), θ_j = jπ/N; unknowns r_j and two epigraph variables t_0,
// t_1. Minimise t_0 + t_1 subject to
//   |f_jᵀ d_k| ≤ t_k · γ_E(d_k)   (gauge in the two design directions, relative to the ellipse)
//   |cᵀx_j| ≤ 1                    (containment in the constraint)
//   Nagumo at every vertex (above), convexity at every vertex,
//   f_jᵀP⁻¹f_j ≤ cᵀP⁻¹c            (the polygon contains the seed ellipse).
// The design directions are the state at rest d_0 = (1, 0) (the largest reference jump from
// rest) and the ramp state d_1 = (−k_d/k_p, 1) (the steady lag of a reference moving at 1 m/s).
#pragma once

#include "core/common/types.h"

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>

namespace derg::governor {

inline constexpr int kPolygonMaxVertices = 128;

// A centrally symmetric polygon in (e, ė): vertices ±x_j, facets ±f_j (f_j between x_j and
// x_{j+1}, x_N = −x_0).
struct InvariantPolygon {
  int n = 0;                                                // vertex pairs N
  std::array<Eigen::Vector2d, kPolygonMaxVertices> vertex;  // x_j, j < n
  std::array<Eigen::Vector2d, kPolygonMaxVertices> facet;   // f_j, j < n: f_jᵀx = 1 on facet j
  double support_c = 1.0;                                   // h(c) of the constraint row it was built for
  double support_e = 1.0;                                   // h((1, 0)): largest |e| on the unit polygon

  // Sets the facets from the vertices.
  void finish();
  // Gauge γ(y) = max_j |f_jᵀy| of a 2-D state (the polygon is {γ ≤ 1}).
  double gauge(double e, double ed) const;
  // Directional gauge of a 3-D state with equal gains on the axes it spans: max over unit n of
  // γ(nᵀe, nᵀė) = max_j ‖f_j,0·e + f_j,1·ė‖ (exact).
  double gauge_dir(const Vec3& e, const Vec3& ed) const;
  // max |cᵀx| over the vertices (the support function of the symmetric polygon).
  double support(const Eigen::Vector2d& c) const;
  // Capsule of the future positions of a 3-D state with equal gains on the axes it spans, for the
  // position polygon (docs/theory.md §7 "Polygon capsule"): the positions with v frozen stay in
  // K = conv{±support_e·(f_j,0·e + f_j,1·ė)}, a centrally symmetric polygon in span(e, ė) with
  // support function support_e·γ(nᵀe, nᵀė); the capsule holds K.
  struct Capsule {
    Vec3 u = Vec3::Zero();  // unit axis (zero: K is the point 0)
    Vec3 w = Vec3::Zero();  // unit direction across the axis in span(e, ė) (zero: K is a segment or a point)
    double r_par = 0.0;     // K ⊂ capsule on [−r_par·u, r_par·u] of radius r_perp, m
    double r_perp = 0.0;    // half the smallest width of K, m
  };
  Capsule capsule(const Vec3& e, const Vec3& ed) const;
  // Largest residual of the λ-contractivity (Nagumo) conditions, scaled by the vertex size;
  // ≤ 0 proves invariance.
  double nagumo_residual(double kp, double kd, double lambda) const;
  // Smallest turn cross(x_j − x_{j−1}, x_{j+1} − x_j) over the vertices; ≥ 0: convex.
  double convexity_margin() const;
};

struct PolygonSpec {
  double kp = 7.0, kd = 4.0;                        // PD gains per unit mass
  Eigen::Vector2d c{1.0, 0.0};                      // constraint row |cᵀx| ≤ h
  Eigen::Matrix2d P = Eigen::Matrix2d::Identity();  // seed ellipse (invariant with the same decay)
  double lambda = 0.25;                             // gauge decay λ, 1/s
  int n = 32;                                       // vertex pairs
};

struct PolygonResult {
  InvariantPolygon poly;
  bool ok = false;
  std::string message;    // why not ok
  double solve_ms = 0.0;  // wall time of the NLP
  int evaluations = 0;    // NLP iterations (objective evaluations)
  double nagumo = 0.0;    // nagumo_residual of the result (≤ 0)
  // Design figures γ(d)·h(c) (the constraint value a unit of d uses; smaller is better), of the
  // polygon and of the seed ellipse √(dᵀPd · cᵀP⁻¹c).
  double rest = 0.0, ramp = 0.0, rest_ellipse = 0.0, ramp_ellipse = 0.0;
};

// Solves the NLP for one spec (no cache).
PolygonResult solve_invariant_polygon(const PolygonSpec& spec);

// Memoised solve: one process-wide cache keyed by the spec's numbers (thread-safe); the result
// lives as long as the process.
std::shared_ptr<const PolygonResult> invariant_polygon(const PolygonSpec& spec);

}  // namespace derg::governor
