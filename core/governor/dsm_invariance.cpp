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
  // K lies in span(e, ė): the work is done in an orthonormal basis (b1, b2) of that plane,
  // [e ė] = [b1 b2]·R, so that q_j has the coordinates support_e·R f_j (the geometry does not
  // depend on the basis chosen).
  Capsule out;
  const double ne = e.squaredNorm(), ned = ed.squaredNorm();
  if (!(std::max(ne, ned) > 1e-30)) return out;  // K is the point 0 (or the state is not finite)
  // b1 along the longer of e and ė; b2 across it, in the plane when the other is not parallel.
  const bool e_first = ne >= ned;
  const Vec3& c1 = e_first ? e : ed;
  const Vec3& c2 = e_first ? ed : e;
  const double n1 = std::sqrt(std::max(ne, ned));
  const Vec3 b1 = c1 / n1;
  const double t = b1.dot(c2);
  const Vec3 res = c2 - t * b1;
  const double n2 = res.norm();
  const Vec3 b2 = n2 > 1e-12 * n1 ? Vec3(res / n2) : b1.unitOrthogonal();
  // Coordinates of e and ė in (b1, b2).
  const Eigen::Vector2d E = e_first ? Eigen::Vector2d(n1, 0.0) : Eigen::Vector2d(t, n2);
  const Eigen::Vector2d Ed = e_first ? Eigen::Vector2d(t, n2) : Eigen::Vector2d(n1, 0.0);
  std::array<Eigen::Vector2d, kPolygonMaxVertices> q;
  double scale = 0.0;
  for (int j = 0; j < n; ++j) {
    q[j] = support_e * (facet[j].x() * E + facet[j].y() * Ed);
    scale = std::max(scale, q[j].squaredNorm());
  }
  // The width of a convex polygon is smallest across one of its edges, and half the width of a
  // centrally symmetric one across edge j is the distance of that edge's line from the centre.
  // The axis is parallel to the edge of the smallest distance.
  int best = -1;
  double best_cr2 = 0.0, best_L2 = 1.0;
  Eigen::Vector2d axis = Eigen::Vector2d::Zero();
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d d = (j + 1 < n ? Eigen::Vector2d(q[j + 1]) : Eigen::Vector2d(-q[0])) - q[j];
    const double L2 = d.squaredNorm();
    if (!(L2 > 1e-24 * scale)) continue;  // a repeated vertex: no edge
    const double cr = cross2(q[j], d);
    // Squared distance cr²/L2, compared without dividing.
    if (best < 0 || cr * cr * best_L2 < best_cr2 * L2) {
      best = j;
      best_cr2 = cr * cr;
      best_L2 = L2;
      axis = d;
    }
  }
  if (best < 0) {
    // Every edge degenerate: K is the segment through its farthest vertex.
    int far = 0;
    for (int j = 1; j < n; ++j)
      if (q[j].squaredNorm() > q[far].squaredNorm()) far = j;
    axis = q[far];
  }
  const Eigen::Vector2d u = axis.normalized(), w(-u.y(), u.x());
  // Radius: the largest distance of a vertex from the axis line (for a convex K the edge distance
  // above; taken over the vertices so that the containment does not rest on convexity). The
  // capsule is convex, so it holds K when it holds the vertices.
  std::array<double, kPolygonMaxVertices> sv, pv;
  double rp = 0.0;
  for (int j = 0; j < n; ++j) {
    sv[j] = std::abs(u.dot(q[j]));
    pv[j] = std::abs(w.dot(q[j]));
    rp = std::max(rp, pv[j]);
  }
  out.r_perp = rp;
  // Half-length: the shortest axis whose capsule of that radius holds every vertex, |s_j| beyond
  // the end by at most √(r_perp² − p_j²) (the rounded cap).
  for (int j = 0; j < n; ++j)
    if (sv[j] > out.r_par)  // the cap's allowance is ≥ 0: only a vertex beyond the present end can lengthen it
      out.r_par = std::max(out.r_par, sv[j] - std::sqrt(std::max(0.0, (rp - pv[j]) * (rp + pv[j]))));
  out.u = u.x() * b1 + u.y() * b2;
  // Across the axis in the plane; none when K is a segment (its vertices all on the axis).
  if (rp > 1e-12 * std::sqrt(scale)) out.w = w.x() * b1 + w.y() * b2;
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
