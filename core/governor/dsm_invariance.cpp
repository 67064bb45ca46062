// Invariant polygons of the PD translational loop by a small NLP (docs/theory.md §3.4).
#include "core/governor/dsm_invariance.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <tuple>
#include <vector>

namespace derg::governor {

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Facet through a and b (counter-clockwise): f with fᵀa = fᵀb = 1.
Eigen::Vector2d facet_through(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  return Eigen::Vector2d(d.y(), -d.x()) / cross2(a, b);
}

}  // namespace

void InvariantPolygon::finish() {
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d next = j + 1 < n ? vertex[j + 1] : Eigen::Vector2d(-vertex[0]);
    facet[j] = facet_through(vertex[j], next);
  }
  support_e = support({1.0, 0.0});
}

double InvariantPolygon::gauge(double e, double ed) const {
  double g = 0.0;
  for (int j = 0; j < n; ++j) g = std::max(g, std::abs(facet[j].x() * e + facet[j].y() * ed));
  return g;
}

double InvariantPolygon::gauge_dir(const Vec3& e, const Vec3& ed) const {
  // ‖a e + b ė‖² = a² ‖e‖² + 2ab eᵀė + b² ‖ė‖²: three dot products, then N quadratic forms.
  const double g00 = e.squaredNorm(), g01 = e.dot(ed), g11 = ed.squaredNorm();
  double g2 = 0.0;
  for (int j = 0; j < n; ++j) {
    const double a = facet[j].x(), b = facet[j].y();
    g2 = std::max(g2, a * a * g00 + 2.0 * a * b * g01 + b * b * g11);
  }
  return std::sqrt(std::max(0.0, g2));
}

double InvariantPolygon::support(const Eigen::Vector2d& c) const {
  double h = 0.0;
  for (int j = 0; j < n; ++j) h = std::max(h, std::abs(c.dot(vertex[j])));
  return h;
}

InvariantPolygon::Capsule InvariantPolygon::capsule(const Vec3& e, const Vec3& ed) const {
  // docs/theory.md §7 "Polygon capsule": for every unit n the future n·e stays below
  // support_e·γ(nᵀe, nᵀė), the support function of K = conv{±q_j}, q_j = support_e·(f_j,0 e + f_j,1 ė)
  // (γ is the support function of conv{±f_j}, mapped by [e ė]). K's boundary runs
  // q_0, …, q_{N−1}, −q_0, … (the facets' order), so edge j joins q_j and q_{j+1} (q_N = −q_0).
  Capsule out;
  std::array<Vec3, kPolygonMaxVertices> q;
  double scale = 0.0;
  for (int j = 0; j < n; ++j) {
    q[j] = support_e * (facet[j].x() * e + facet[j].y() * ed);
    scale = std::max(scale, q[j].squaredNorm());
  }
  if (!(scale > 1e-30)) return out;  // K is the point 0 (or the state is not finite)
  // The width of a convex polygon is smallest across one of its edges, and half the width of a
  // centrally symmetric one across edge j is the distance of that edge's line from the centre.
  // The axis is parallel to the edge of the smallest distance.
  int best = -1;
  double best_d2 = 0.0;
  Vec3 axis = Vec3::Zero();
  for (int j = 0; j < n; ++j) {
    const Vec3 d = (j + 1 < n ? Vec3(q[j + 1]) : Vec3(-q[0])) - q[j];
    const double L2 = d.squaredNorm();
    if (!(L2 > 1e-24 * scale)) continue;  // a repeated vertex: no edge
    const double d2 = q[j].cross(d).squaredNorm() / L2;
    if (best < 0 || d2 < best_d2) {
      best = j;
      best_d2 = d2;
      axis = d;
    }
  }
  if (best < 0) {
    // Every edge degenerate: K is the segment through its farthest vertex.
    int far = 0;
    for (int j = 1; j < n; ++j)
      if (q[j].squaredNorm() > q[far].squaredNorm()) far = j;
    axis = q[far];
    best = far;
  }
  out.u = axis.normalized();
  // Radius: the largest distance of a vertex from the axis line (for a convex K the edge distance
  // above; taken over the vertices so that the containment does not rest on convexity). The
  // capsule is convex, so it holds K when it holds the vertices.
  std::array<double, kPolygonMaxVertices> s, p2;
  double rp2 = 0.0;
  for (int j = 0; j < n; ++j) {
    s[j] = out.u.dot(q[j]);
    p2[j] = (q[j] - s[j] * out.u).squaredNorm();  // not ‖q‖² − s², which cancels for a segment
    rp2 = std::max(rp2, p2[j]);
  }
  out.r_perp = std::sqrt(rp2);
  // Half-length: the shortest axis whose capsule of that radius holds every vertex, |s_j| beyond
  // the end by at most √(r_perp² − p_j²) (the rounded cap).
  for (int j = 0; j < n; ++j) out.r_par = std::max(out.r_par, std::abs(s[j]) - std::sqrt(std::max(0.0, rp2 - p2[j])));
  const Vec3 across = q[best] - out.u.dot(q[best]) * out.u;
  if (across.squaredNorm() > 1e-24 * scale) out.w = across.normalized();
  return out;
}

double InvariantPolygon::nagumo_residual(double kp, double kd, double lambda) const {
  Eigen::Matrix2d A;
  A << lambda, 1.0, -kp, -kd + lambda;
  double r = -1e300;
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d prev = j > 0 ? facet[j - 1] : Eigen::Vector2d(-facet[n - 1]);
    const Eigen::Vector2d ax = A * vertex[j];
    // fᵀx = 1 on both adjacent facets: the residual is the rate of fᵀx relative to its value.
    r = std::max({r, prev.dot(ax), facet[j].dot(ax)});
  }
  return r;
}

double InvariantPolygon::convexity_margin() const {
  double m = 1e300;
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d prev = j > 0 ? vertex[j - 1] : Eigen::Vector2d(-vertex[n - 1]);
    const Eigen::Vector2d next = j + 1 < n ? vertex[j + 1] : Eigen::Vector2d(-vertex[0]);
    m = std::min(m, cross2(vertex[j] - prev, next - vertex[j]) / vertex[j].squaredNorm());
  }
  return m;
}

namespace {

// The NLP's data: rays, design directions and the seed ellipse.
struct Nlp {
  int n = 0;
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();  // A + λI
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> ray;  // b(θ_j)
  std::array<Eigen::Vector2d, 2> dir;
  std::array<double, 2> gE{};                            // seed-ellipse gauge of the design directions
  Eigen::Matrix2d Pinv_s = Eigen::Matrix2d::Identity();  // P⁻¹ / (cᵀP⁻¹c)
  double a_scale = 1.0;
  int evaluations = 0;

  int constraints() const { return 10 * n; }

  void polygon(const double* z, InvariantPolygon& p) const {
    p.n = n;
    for (int j = 0; j < n; ++j) p.vertex[j] = z[j] * ray[j];
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d next = j + 1 < n ? p.vertex[j + 1] : Eigen::Vector2d(-p.vertex[0]);
      p.facet[j] = facet_through(p.vertex[j], next);
    }
  }

  // All constraints g(z) ≤ 0 at z.
  void eval(const double* z, double* g) const {
    InvariantPolygon p;
    polygon(z, p);
    const double t0 = z[n], t1 = z[n + 1];
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d& x = p.vertex[j];
      const Eigen::Vector2d& f = p.facet[j];
      const Eigen::Vector2d prev_f = j > 0 ? p.facet[j - 1] : Eigen::Vector2d(-p.facet[n - 1]);
      const Eigen::Vector2d prev_x = j > 0 ? p.vertex[j - 1] : Eigen::Vector2d(-p.vertex[n - 1]);
      const Eigen::Vector2d next_x = j + 1 < n ? p.vertex[j + 1] : Eigen::Vector2d(-p.vertex[0]);
      const Eigen::Vector2d ax = A * x;
      double* r = g + 10 * j;
      r[0] = c.dot(x) - 1.0;
      r[1] = -c.dot(x) - 1.0;
      r[2] = prev_f.dot(ax) / a_scale;
      r[3] = f.dot(ax) / a_scale;
      r[4] = -cross2(x - prev_x, next_x - x) / x.squaredNorm();
      r[5] = f.dot(Pinv_s * f) - 1.0;
      r[6] = f.dot(dir[0]) / gE[0] - t0;
      r[7] = -f.dot(dir[0]) / gE[0] - t0;
      r[8] = f.dot(dir[1]) / gE[1] - t1;
      r[9] = -f.dot(dir[1]) / gE[1] - t1;
    }
  }
};

void constraints_cb(unsigned m, double* result, unsigned nz, const double* z, double* grad, void* data) {
  const Nlp& p = *static_cast<const Nlp*>(data);
  p.eval(z, result);
  if (!grad) return;
  // Central differences (the constraints are rational in r, cheap and smooth away from r = 0).
  std::vector<double> zp(z, z + nz), gp(m), gm(m);
  for (unsigned i = 0; i < nz; ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(z[i]));
    zp[i] = z[i] + h;
    p.eval(zp.data(), gp.data());
    zp[i] = z[i] - h;
    p.eval(zp.data(), gm.data());
    zp[i] = z[i];
    for (unsigned k = 0; k < m; ++k) grad[k * nz + i] = (gp[k] - gm[k]) / (2.0 * h);
  }
}

double objective_cb(unsigned nz, const double* z, double* grad, void* data) {
  Nlp& p = *static_cast<Nlp*>(data);
  ++p.evaluations;
  if (grad) {
    for (unsigned i = 0; i < nz; ++i) grad[i] = 0.0;
    grad[nz - 2] = grad[nz - 1] = 1.0;
  }
  return z[nz - 2] + z[nz - 1];
}

}  // namespace

PolygonResult solve_invariant_polygon(const PolygonSpec& s) {
  PolygonResult out;
  const auto t_start = std::chrono::steady_clock::now();
  if (!(s.kp > 0.0 && s.kd > 0.0 && s.lambda >= 0.0 && s.n >= 4 && s.n <= kPolygonMaxVertices && s.c.allFinite() &&
        s.c.norm() > 0.0 && s.P.allFinite())) {
    out.message = "invalid polygon specification";
    return out;
  }
  Nlp nlp;
  nlp.n = s.n;
  nlp.A << s.lambda, 1.0, -s.kp, -s.kd + s.lambda;
  nlp.a_scale = s.kp + s.kd + 1.0;
  nlp.c = s.c;
  const Eigen::Matrix2d Pinv = s.P.inverse();
  const double sc = s.c.dot(Pinv * s.c);
  nlp.Pinv_s = Pinv / sc;
  // Rays through the boundary of the seed ellipse {yᵀPy ≤ 1/sc}: b(θ) = L (cos θ, sin θ)/√sc,
  // L Lᵀ = P⁻¹ (det L > 0 keeps the order counter-clockwise).
  const Eigen::Matrix2d L = Pinv.llt().matrixL();
  nlp.ray.resize(static_cast<std::size_t>(s.n));
  for (int j = 0; j < s.n; ++j) {
    const double th = M_PI * j / s.n;
    nlp.ray[static_cast<std::size_t>(j)] = L * Eigen::Vector2d(std::cos(th), std::sin(th)) / std::sqrt(sc);
  }
  nlp.dir = {Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(-s.kd / s.kp, 1.0)};
  for (int k = 0; k < 2; ++k) nlp.gE[k] = std::sqrt(nlp.dir[k].dot(s.P * nlp.dir[k]) * sc);

  // Start: the polygon inscribed in the seed ellipse (r = 1), t at its figures.
  std::vector<double> z(static_cast<std::size_t>(s.n) + 2, 1.0);
  {
    InvariantPolygon p;
    nlp.polygon(z.data(), p);
    z[s.n] = p.gauge(1.0, 0.0) / nlp.gE[0];
    z[s.n + 1] = p.gauge(nlp.dir[1].x(), nlp.dir[1].y()) / nlp.gE[1];
  }
  std::vector<double> lo(z.size(), 0.5), hi(z.size(), 50.0);
  lo[s.n] = lo[s.n + 1] = 0.0;
  hi[s.n] = hi[s.n + 1] = 10.0;
  try {
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(z.size()));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(objective_cb, &nlp);
    opt.add_inequality_mconstraint(constraints_cb, &nlp, std::vector<double>(nlp.constraints(), 1e-10));
    opt.set_xtol_rel(1e-9);
    opt.set_ftol_rel(1e-12);
    opt.set_maxeval(3000);
    double f = 0.0;
    opt.optimize(z, f);
  } catch (const std::exception& ex) {
    // A round-off stop still leaves a point; it is verified below like any other.
    out.message = std::string("NLopt: ") + ex.what();
  }
  out.evaluations = nlp.evaluations;
  nlp.polygon(z.data(), out.poly);
  out.poly.support_c = out.poly.support(s.c);
  out.poly.support_e = out.poly.support({1.0, 0.0});
  out.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();

  // Verification from the final vertices alone (independent of the solver's tolerances):
  // convexity, and the Nagumo conditions with λ = 0 (invariance) and the decay actually certified.
  out.nagumo = out.poly.nagumo_residual(s.kp, s.kd, 0.0);
  const double certified = -out.nagumo;  // D⁺γ ≤ −certified·γ
  const double h = out.poly.support_c;
  out.rest = out.poly.gauge(1.0, 0.0) * h;
  out.ramp = out.poly.gauge(nlp.dir[1].x(), nlp.dir[1].y()) * h;
  out.rest_ellipse = nlp.gE[0];
  out.ramp_ellipse = nlp.gE[1];
  if (!(out.poly.convexity_margin() >= -1e-9)) {
    out.message = "the polygon is not convex";
    return out;
  }
  if (!(certified >= 0.9 * s.lambda) || !(h > 0.0) || !std::isfinite(out.ramp)) {
    out.message = "no invariant polygon with decay " + std::to_string(s.lambda) + " 1/s was found (certified " +
                  std::to_string(certified) + " 1/s)";
    return out;
  }
  out.ok = true;
  out.message.clear();
  return out;
}

std::shared_ptr<const PolygonResult> invariant_polygon(const PolygonSpec& s) {
  using Key = std::tuple<double, double, double, double, double, double, double, double, int>;
  static std::mutex mu;
  static std::map<Key, std::shared_ptr<const PolygonResult>> cache;
  const Key key{s.kp, s.kd, s.c.x(), s.c.y(), s.P(0, 0), s.P(0, 1), s.P(1, 1), s.lambda, s.n};
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  auto r = std::make_shared<const PolygonResult>(solve_invariant_polygon(s));
  cache.emplace(key, r);
  return r;
}

}  // namespace derg::governor
