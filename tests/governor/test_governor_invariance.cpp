// The invariance DSM (docs/theory.md §3.4): the offline NLP's polygons are certified invariant,
// contained in their constraints and larger than the level sets they start from; trajectories
// from their boundary stay inside; the support functions match brute force; the cache, the
// model's terms and the settings' checks.
#include "core/control/lee_controller.h"
#include "core/governor/dsm_invariance.h"
#include "core/governor/governor.h"
#include "core/governor/governor_model.h"
#include "core/governor/governor_settings.h"
#include "core/governor/optimal_p.h"
#include "core/model/quadrotor.h"
#include "core/world/room.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

using namespace derg;
using namespace derg::governor;

namespace {

constexpr double kKp = 7.0, kKd = 4.0;  // Crazyflie position gains (control::LeeGains)

PolygonSpec thrust_spec(double kp = kKp, double kd = kKd, double mu = 0.5, int n = 32) {
  PolygonSpec s;
  s.kp = kp;
  s.kd = kd;
  s.c = Eigen::Vector2d(kp, kd);
  s.P = optimal_p(kp, kd, s.c, mu).P;
  s.lambda = 0.5 * mu;
  s.n = n;
  return s;
}

PolygonSpec position_spec(double kp = kKp, double kd = kKd, double mu = 0.5, int n = 32) {
  PolygonSpec s = thrust_spec(kp, kd, mu, n);
  s.c = Eigen::Vector2d(1.0, 0.0);
  s.P = traditional_p(kp, kd, 0.5);
  return s;
}

// One RK4 step of the PD loop ẋ = A x with v frozen.
Eigen::Vector2d rk4(const Eigen::Vector2d& x, double kp, double kd, double h) {
  auto f = [&](const Eigen::Vector2d& y) { return Eigen::Vector2d(y.y(), -kp * y.x() - kd * y.y()); };
  const Eigen::Vector2d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
  return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// Largest |cᵀx(t)| from x0 over [0, T]: the maximal-invariant (O_∞) figure of x0.
double peak_along(const Eigen::Vector2d& x0, const Eigen::Vector2d& c, double kp, double kd) {
  Eigen::Vector2d x = x0;
  double m = std::abs(c.dot(x));
  for (int k = 0; k < 10000; ++k) {
    x = rk4(x, kp, kd, 1e-3);
    m = std::max(m, std::abs(c.dot(x)));
  }
  return m;
}

// Reproducible random numbers for the sampled checks.
struct Rng {
  std::mt19937_64 gen;
  explicit Rng(unsigned seed) : gen(seed) {}
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(gen); }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
};

model::VehicleParams params() { return model::VehicleParams{}; }

world::World room() {
  world::World w;
  w.room.min = Vec3(-2, -2, 0);
  w.room.max = Vec3(2, 2, 2.5);
  return w;
}

}  // namespace

// The NLP finds, for both rows, a convex polygon with the certified decay, containing the seed
// ellipse, whose ramp figure (thrust) or at-rest figure (position) is smaller than the ellipse's.
TEST(Invariance, PolygonsAreCertifiedAndLargerThanTheLevelSets) {
  for (int row = 0; row < 2; ++row) {
    const PolygonSpec s = row == 0 ? thrust_spec() : position_spec();
    const PolygonResult r = solve_invariant_polygon(s);
    ASSERT_TRUE(r.ok) << r.message;
    std::printf(
        "%s row: %d vertices, solved in %.1f ms (%d iterations); certified decay %.4f 1/s (asked %.4f); "
        "at rest %.4f (ellipse %.4f), ramp %.4f (ellipse %.4f)\n",
        row == 0 ? "thrust" : "position", 2 * r.poly.n, r.solve_ms, r.evaluations, -r.nagumo, s.lambda, r.rest,
        r.rest_ellipse, r.ramp, r.ramp_ellipse);
    EXPECT_LE(r.nagumo, -0.9 * s.lambda);
    EXPECT_GE(r.poly.convexity_margin(), -1e-9);
    // Contains the seed ellipse {yᵀPy ≤ 1/(cᵀP⁻¹c)} (scaled like the polygon, h(c) = 1), to the
    // solver's constraint tolerance (SLSQP leaves ≈ 2·10⁻⁶ on an active facet; this property is
    // about size, not safety, which is verified exactly from the vertices).
    const Eigen::Matrix2d Pinv = s.P.inverse();
    const double sc = s.c.dot(Pinv * s.c);
    for (int j = 0; j < r.poly.n; ++j) {
      const Eigen::Vector2d f = r.poly.facet[j] * r.poly.support_c;
      EXPECT_LE(f.dot(Pinv * f), sc * (1.0 + 1e-5)) << "facet " << j;
    }
    EXPECT_LE(r.rest, r.rest_ellipse * (1.0 + 1e-6));
    EXPECT_LE(r.ramp, r.ramp_ellipse * (1.0 + 1e-6));
    // No invariant set inside the constraint can beat the maximal one (O_∞): the figures stay
    // above the peaks of |cᵀx(t)| from the design states.
    const double peak_rest = peak_along({1.0, 0.0}, s.c, s.kp, s.kd);
    const double peak_ramp = peak_along({-s.kd / s.kp, 1.0}, s.c, s.kp, s.kd);
    std::printf("  maximal invariant set: at rest %.4f, ramp %.4f\n", peak_rest, peak_ramp);
    EXPECT_GE(r.rest, peak_rest * (1.0 - 1e-6));
    EXPECT_GE(r.ramp, peak_ramp * (1.0 - 1e-6));
    if (row == 0) EXPECT_LT(r.ramp, 0.6 * r.ramp_ellipse);  // thrust: the ramp state uses < 60 %
    else EXPECT_LT(r.rest, 0.9 * r.rest_ellipse);           // position: jumps from rest > 11 % longer
  }
}

// (a) Invariance: from 4000 points on the boundary of each polygon the PD loop never leaves it,
// and the gauge decays at least at the certified rate (up to the integration error).
TEST(Invariance, TrajectoriesFromTheBoundaryStayInside) {
  for (const PolygonSpec& s : {thrust_spec(), position_spec(), thrust_spec(3.0, 2.0), position_spec(15.0, 8.0)}) {
    const PolygonResult r = solve_invariant_polygon(s);
    ASSERT_TRUE(r.ok) << r.message;
    const InvariantPolygon& p = r.poly;
    double worst = 0.0, worst_decay = 0.0;
    for (int k = 0; k < 4000; ++k) {
      const int j = k % p.n;
      const double u = (k / p.n + 0.5) / (4000.0 / p.n);
      const Eigen::Vector2d next = j + 1 < p.n ? p.vertex[j + 1] : Eigen::Vector2d(-p.vertex[0]);
      Eigen::Vector2d x = (1.0 - u) * p.vertex[j] + u * next;
      if (k % 2) x = -x;
      ASSERT_NEAR(p.gauge(x.x(), x.y()), 1.0, 1e-9);
      double t = 0.0;
      for (int i = 0; i < 3000; ++i) {  // 3 s
        x = rk4(x, s.kp, s.kd, 1e-3);
        t += 1e-3;
        const double g = p.gauge(x.x(), x.y());
        worst = std::max(worst, g - 1.0);
        worst_decay = std::max(worst_decay, g - std::exp(-0.9 * s.lambda * t));
      }
    }
    std::printf("k_p %.0f, k_d %.0f, c = (%.0f, %.0f): largest gauge excess %.2e, over the decay %.2e\n", s.kp, s.kd,
                s.c.x(), s.c.y(), worst, worst_decay);
    EXPECT_LE(worst, 1e-9);
    EXPECT_LE(worst_decay, 1e-9);
  }
}

// (a) in 3-D: the directional gauge max_n γ(n·e, n·ė) does not increase along the loop with equal
// gains, from random states scaled onto its boundary.
TEST(Invariance, DirectionalGaugeIsNonIncreasingIn3D) {
  const PolygonResult r = solve_invariant_polygon(thrust_spec());
  ASSERT_TRUE(r.ok);
  Rng rng(7);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    Vec3 e(rng.normal(), rng.normal(), rng.normal()), ed(rng.normal(), rng.normal(), rng.normal());
    ed *= std::sqrt(kKp);
    const double g0 = r.poly.gauge_dir(e, ed);
    e /= g0;
    ed /= g0;
    for (int i = 0; i < 2000; ++i) {
      // Three decoupled axes, each the 2-D loop.
      for (int a = 0; a < 3; ++a) {
        const Eigen::Vector2d x = rk4({e[a], ed[a]}, kKp, kKd, 1e-3);
        e[a] = x.x();
        ed[a] = x.y();
      }
      worst = std::max(worst, r.poly.gauge_dir(e, ed) - 1.0);
    }
  }
  EXPECT_LE(worst, 1e-9);
}

// (b) Containment: the support function from the vertices matches the largest value over
// points sampled inside the polygon, and in 3-D the thrust row ‖K_p e + K_d ė‖ over states with
// directional gauge ≤ 1 never exceeds it.
TEST(Invariance, SupportFunctionMatchesBruteForce) {
  Rng rng(11);
  for (const PolygonSpec& s : {thrust_spec(), position_spec()}) {
    const PolygonResult r = solve_invariant_polygon(s);
    ASSERT_TRUE(r.ok);
    const InvariantPolygon& p = r.poly;
    double xmax = 0.0, ymax = 0.0;
    for (int j = 0; j < p.n; ++j) {
      xmax = std::max(xmax, std::abs(p.vertex[j].x()));
      ymax = std::max(ymax, std::abs(p.vertex[j].y()));
    }
    for (const Eigen::Vector2d& c : {s.c, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.3, -1.0)}) {
      double best = 0.0;
      for (int k = 0; k < 400000; ++k) {
        const Eigen::Vector2d y(xmax * rng.uniform(-1.0, 1.0), ymax * rng.uniform(-1.0, 1.0));
        if (p.gauge(y.x(), y.y()) <= 1.0) best = std::max(best, std::abs(c.dot(y)));
      }
      const double h = p.support(c);
      EXPECT_LE(best, h * (1.0 + 1e-12));
      EXPECT_GE(best, 0.98 * h);
    }
  }
  // 3-D thrust row.
  const PolygonResult r = solve_invariant_polygon(thrust_spec());
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    Vec3 e(rng.normal(), rng.normal(), rng.normal()), ed(rng.normal(), rng.normal(), rng.normal());
    const double g = r.poly.gauge_dir(e, ed);
    e /= g;
    ed /= g;
    worst = std::max(worst, (kKp * e + kKd * ed).norm() / r.poly.support_c);
  }
  EXPECT_LE(worst, 1.0 + 1e-12);
  EXPECT_GE(worst, 0.9);
}

// The model: the invariance DSM's terms certify their constraints. From states on the boundary
// of the thrust set (Δ_T = 0) and of a wall set, the linear loop keeps ‖K_p e + K_d ė‖ ≤ a and the
// wall, and the terms never increase beyond 0 from inside... (sampled, both with equal gains and
// with z gains differing).
TEST(Invariance, ModelTermsKeepTheirConstraints) {
  for (const bool aniso : {false, true}) {
    control::LeeGains g;
    if (aniso) {
      g.kp_z = 12.0;
      g.kd_z = 6.0;
    }
    GovernorConfig c;
    c.dsm = DsmType::Invariance;
    Error err;
    ModelPtr mp = make_model(c, room(), params(), g, 0.1, err, 0.002);
    ASSERT_TRUE(mp) << err.str();
    const Model& m = *mp;
    EXPECT_TRUE(m.invariance);
    EXPECT_EQ(m.isotropic, !aniso);
    const double a = m.a_max - m.err_a;
    Rng rng(3);
    double worst_thrust = 0.0, worst_wall = 0.0, worst_ball = 0.0;
    const Vec3 n = Vec3(0.3, -0.5, 0.8).normalized();
    for (int k = 0; k < 300; ++k) {
      Vec3 e(rng.normal(), rng.normal(), rng.normal()), ed(rng.normal(), rng.normal(), rng.normal());
      ed *= 2.0;
      const double G = inv_thrust_bound(m, e, ed);
      e *= a / G;  // onto the boundary of the thrust set
      ed *= a / G;
      const double reach0 = inv_reach_along(m, e, ed, n), ball0 = inv_reach_ball(m, e, ed);
      for (int i = 0; i < 3000; ++i) {
        for (int ax = 0; ax < 3; ++ax) {
          const Eigen::Vector2d x = rk4({e[ax], ed[ax]}, m.kp[ax], m.kd[ax], 1e-3);
          e[ax] = x.x();
          ed[ax] = x.y();
        }
        worst_thrust = std::max(worst_thrust, (m.kp.cwiseProduct(e) + m.kd.cwiseProduct(ed)).norm() / a - 1.0);
        worst_wall = std::max(worst_wall, n.dot(e) - reach0);
        worst_ball = std::max(worst_ball, e.norm() - ball0);
        // The bounds themselves never increase.
        worst_thrust = std::max(worst_thrust, inv_thrust_bound(m, e, ed) / a - 1.0);
      }
    }
    std::printf("%s gains: largest excess thrust %.2e, wall %.2e m, ball %.2e m\n", aniso ? "unequal" : "equal",
                worst_thrust, worst_wall, worst_ball);
    EXPECT_LE(worst_thrust, 1e-9);
    EXPECT_LE(worst_wall, 1e-9);
    EXPECT_LE(worst_ball, 1e-9);
  }
}

// The polygons are solved once per gain set: a second model shares them and builds fast.
TEST(Invariance, PolygonsAreCachedPerGainSet) {
  GovernorConfig c;
  c.dsm = DsmType::Invariance;
  c.invariance_vertices = 40;  // a spec no other test uses, so the first build solves
  Error err;
  const auto t0 = std::chrono::steady_clock::now();
  ModelPtr a = make_model(c, room(), params(), control::LeeGains{}, 0.1, err, 0.002);
  const auto t1 = std::chrono::steady_clock::now();
  ModelPtr b = make_model(c, room(), params(), control::LeeGains{}, 0.1, err, 0.002);
  const auto t2 = std::chrono::steady_clock::now();
  ASSERT_TRUE(a && b) << err.str();
  EXPECT_EQ(a->inv_thrust[0].get(), b->inv_thrust[0].get());
  EXPECT_EQ(a->inv_pos[1].get(), b->inv_pos[1].get());
  const double first = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double second = std::chrono::duration<double, std::milli>(t2 - t1).count();
  std::printf("first model %.1f ms (solves), second %.3f ms (cached)\n", first, second);
  EXPECT_LT(second, first);
  EXPECT_LT(first, 1000.0);  // under a second: computed at start-up, no precompute step needed
}

// (e) Bad input: the vertex count is range- and integer-checked, naming the field.
TEST(Invariance, VertexCountIsValidatedNamingTheField) {
  for (const double nv : {7.0, 129.0, 20.5}) {
    GovernorConfig c;
    c.dsm = DsmType::Invariance;
    c.invariance_vertices = nv;
    Error err;
    EXPECT_FALSE(make_model(c, room(), params(), control::LeeGains{}, 0.1, err, 0.002));
    EXPECT_NE(err.message.find("governor.invariance_vertices = "), std::string::npos) << err.message;
    EXPECT_NE(err.message.find("integers in [8, 128]"), std::string::npos) << err.message;
  }
}

// The GUI's phase-plane inset with the invariance DSM (§3.4): the polygon of the active term,
// scaled to its budget, and the state's squared gauge V with Δ_term = κ(1 − V): thrust (tubes)
// and the own sphere (spheres).
TEST(Invariance, PhasePlaneShowsTheActiveTermsPolygon) {
  for (const Protocol proto : {Protocol::Tubes, Protocol::Spheres}) {
    GovernorConfig c;
    c.dsm = DsmType::Invariance;
    c.protocol = proto;
    c.model_margin_auto = false;  // the polygon alone: the cover's state part is no polygon (robustness §5)
    Error err;
    ModelPtr mp = make_model(c, room(), params(), control::LeeGains{}, 0.1, err, 0.002);
    ASSERT_TRUE(mp) << err.str();
    const Model& m = *mp;
    State st;
    reset(m, st, Vec3(0.0, 0.0, 1.0));
    // A fast drone behind its reference: thrust limits with tubes, the own sphere with spheres.
    model::QuadState x;
    x.p = Vec3(-0.2, 0.0, 1.0);
    x.v = Vec3(1.0, 0.0, 0.0);
    Input in;
    in.x = &x;
    in.r = Vec3(1.0, 0.0, 1.0);
    Diagnostics d;
    update(m, st, in, &d);
    const int want = proto == Protocol::Tubes ? kDsmThrust : kDsmOwnSet;
    ASSERT_EQ(d.active, want);
    const PhasePlane ph = phase_plane(m, d);
    ASSERT_EQ(ph.term, want);
    const InvariantPolygon& poly = want == kDsmThrust ? m.inv_thrust[0]->poly : m.inv_pos[0]->poly;
    ASSERT_EQ(ph.polygon.size(), static_cast<std::size_t>(2 * poly.n));
    EXPECT_DOUBLE_EQ(ph.Gamma, 1.0);
    EXPECT_NEAR(c.kappa * (1.0 - ph.V), d.dsm[static_cast<std::size_t>(want)], 1e-9);
    // Every drawn vertex lies on the budget (thrust: a_max − μ_a; own sphere: S − μ_p), and the
    // state lies inside as far as V says.
    const double h = want == kDsmThrust ? poly.support_c : poly.support_e;
    const double budget = want == kDsmThrust ? m.a_max - m.err_a : c.sphere_radius - m.err_p;
    for (const auto& q : ph.polygon) EXPECT_NEAR(poly.gauge(q[0], q[1]) * h, budget, 1e-9 * budget);
    EXPECT_NEAR(poly.gauge(ph.e, ph.edot) * h / budget, std::sqrt(ph.V), 1e-9);
    double area = 0.0;  // counter-clockwise: positive signed area
    for (std::size_t k = 0; k < ph.polygon.size(); ++k) {
      const auto& a = ph.polygon[k];
      const auto& b = ph.polygon[(k + 1) % ph.polygon.size()];
      area += a[0] * b[1] - b[0] * a[1];
    }
    EXPECT_GT(area, 0.0);
    // The quadratic DSMs draw their ellipse: no polygon.
    c.dsm = DsmType::OptimalLyapunov;
    ModelPtr mq = make_model(c, room(), params(), control::LeeGains{}, 0.1, err, 0.002);
    ASSERT_TRUE(mq) << err.str();
    State sq;
    reset(*mq, sq, Vec3(0.0, 0.0, 1.0));
    Diagnostics dq;
    update(*mq, sq, in, &dq);
    EXPECT_TRUE(phase_plane(*mq, dq).polygon.empty());
  }
}

namespace {

// Distance of x from the capsule's segment [p0, p1] minus its radius (> 0: outside).
double capsule_excess(const Vec3& p0, const Vec3& p1, double radius, const Vec3& x) {
  const Vec3 d = p1 - p0;
  const double t = d.squaredNorm() > 0.0 ? std::clamp((x - p0).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - (p0 + t * d)).norm() - radius;
}

// The object one update broadcasts for a state p = v0 + e, ṗ = ė (around v0, the reference the
// update starts from).
Message capsule_of(const Model& m, const Vec3& v0, const Vec3& e, const Vec3& ed) {
  State st;
  reset(m, st, v0);
  model::QuadState x;
  x.p = v0 + e;
  x.v = ed;
  x.f = m.prm.hover_motors();
  Input in;
  in.x = &x;
  in.r = v0;
  update(m, st, in, nullptr);
  return st.last_msg;
}

}  // namespace

// Tubes with the invariance DSM (docs/theory.md §7 "Polygon capsule"): from 2000 random states
// (curved, straight, at rest) the linear loop with v frozen keeps every position inside the
// broadcast capsule, the capsule radius never increases along the way (K is nested), and the
// radius is never above the level-set capsule's on the same state (K lies in the level set's
// ellipse, the polygon containing the seed ellipse); the ratio of the two is reported.
TEST(Invariance, PolygonCapsuleHoldsTheLinearLoopsPositionsAndIsThinner) {
  GovernorConfig c;
  c.protocol = Protocol::Tubes;
  c.dsm = DsmType::Invariance;
  c.model_margin_auto = false;  // the linear loop's capsules, compared exactly (no model-gap margin)
  Error err;
  ModelPtr mi = make_model(c, room(), params(), control::LeeGains{}, 0.1, err, 0.002);
  ASSERT_TRUE(mi) << err.str();
  c.dsm = DsmType::OptimalLyapunov;
  ModelPtr mq = make_model(c, room(), params(), control::LeeGains{}, 0.1, err, 0.002);
  ASSERT_TRUE(mq) << err.str();
  // Both capsules are built on the same position family (§3.3 table).
  ASSERT_TRUE(mi->pos_fam.P[0].isApprox(mq->pos_fam.P[0]));
  const Vec3 v0(0.0, 0.0, 1.2);
  Rng rng(11);
  double worst = -1e9, worst_grow = 0.0, ratio_max = 0.0, ratio_sum = 0.0, len_sum = 0.0;
  double ratio_min = 1e9;
  int n_ratio = 0, n_thinner = 0;
  for (int k = 0; k < 2000; ++k) {
    Vec3 e(rng.normal(), rng.normal(), rng.normal()), ed(rng.normal(), rng.normal(), rng.normal());
    e *= 0.05 * rng.uniform(0.0, 1.0);
    ed *= 0.4 * rng.uniform(0.0, 1.0);
    if (k % 10 == 1) ed = -2.0 * e;  // straight: e ∥ ė, a segment
    if (k % 10 == 2) ed.setZero();   // at rest behind a jump
    if (k % 10 == 3) e.setZero();    // moving through the reference
    const Message mp = capsule_of(*mi, v0, e, ed);
    const Message mqq = capsule_of(*mq, v0, e, ed);
    // The message carries exactly the polygon capsule (of the error the update sees, p − v0).
    const InvariantPolygon::Capsule cap = mi->inv_pos[0]->poly.capsule(Vec3((v0 + e) - v0), ed);
    ASSERT_EQ(mp.radius, cap.r_perp + mi->err_p);
    ASSERT_LE((mp.p1 - (v0 + cap.r_par * cap.u)).norm(), 1e-12);
    // Linear loop per axis, RK4, 6 s (the gauge has decayed by e^{-6λ}, the positions by ≈ e^{-6}).
    Vec3 ee = e, eed = ed;
    for (int i = 0; i < 6000; ++i) {
      worst = std::max(worst, capsule_excess(mp.p0, mp.p1, mp.radius, v0 + ee));
      if (i % 50 == 0) worst_grow = std::max(worst_grow, mi->inv_pos[0]->poly.capsule(ee, eed).r_perp - cap.r_perp);
      for (int ax = 0; ax < 3; ++ax) {
        const Eigen::Vector2d x = rk4({ee[ax], eed[ax]}, kKp, kKd, 1e-3);
        ee[ax] = x.x();
        eed[ax] = x.y();
      }
    }
    const double rq = mqq.radius - mq->err_p;
    EXPECT_LE(cap.r_perp, rq * (1.0 + 1e-5) + 1e-12) << e.transpose() << " / " << ed.transpose();
    if (rq > 1e-4) {
      const double ratio = cap.r_perp / rq;
      ratio_max = std::max(ratio_max, ratio);
      ratio_min = std::min(ratio_min, ratio);
      ratio_sum += ratio;
      len_sum += 2.0 * cap.r_par / (mqq.p1 - mqq.p0).norm();
      n_thinner += ratio < 0.999;
      ++n_ratio;
    }
  }
  std::printf(
      "polygon capsule: largest excess %.2e m, largest radius growth %.2e m; radius / level-set radius over %d "
      "curved states: mean %.3f, min %.3f, max %.3f (%d thinner by > 0.1 %%); axis length ratio mean %.3f\n",
      worst, worst_grow, n_ratio, ratio_sum / n_ratio, ratio_min, ratio_max, n_thinner, len_sum / n_ratio);
  EXPECT_LE(worst, 1e-9);
  EXPECT_LE(worst_grow, 1e-12);
  EXPECT_LE(ratio_max, 1.0 + 1e-5);
  ASSERT_GT(n_ratio, 1000);
  EXPECT_LT(ratio_sum / n_ratio, 0.99);  // measured 0.980
  EXPECT_GT(n_thinner, n_ratio / 2);
}

// The full loop (Lee controller, motors, rigid body; the simulation's rates): a drone flown by the
// governor through curved moves, and at every 20th update the full loop with v frozen from that
// state for 4 s stays inside the capsule the update broadcast. The capsule covers the linear
// loop; the model-gap margin μ_model (model_margin_auto, docs/robustness.md §5) the rest.
TEST(Invariance, PolygonCapsuleHoldsTheFullLoopsPositions) {
  GovernorConfig c;
  c.protocol = Protocol::Tubes;
  c.dsm = DsmType::Invariance;
  c.model_margin_auto = true;
  Error err;
  const model::VehicleParams prm = params();
  const control::LeeGains gains{};
  ModelPtr mp = make_model(c, room(), prm, gains, 0.1, err, 0.002);
  ASSERT_TRUE(mp) << err.str();
  const Model& m = *mp;
  model::QuadState x;
  x.p = Vec3(-1.2, -1.2, 1.0);
  x.f = prm.hover_motors();
  State st;
  reset(m, st, x.p);
  const std::array<Vec3, 4> targets{Vec3(1.2, -1.0, 1.0), Vec3(1.0, 1.2, 1.8), Vec3(-1.2, 0.8, 0.6),
                                    Vec3(0.0, -1.2, 1.4)};
  double worst = -1e9, worst_linear_cover = -1e9;
  int checks = 0;
  for (int k = 0; k < 4 * 1500; ++k) {  // 3 s per target at 500 Hz
    const Vec3 v_before = st.v;
    Input in;
    in.x = &x;
    in.r = targets[static_cast<std::size_t>(k / 1500)];
    in.t = k * 0.002;
    update(m, st, in, nullptr);
    if (k % 20 == 0) {
      const Message msg = st.last_msg;
      model::QuadState y = x;
      for (int i = 0; i < 2000; ++i) {  // 4 s: controller at 500 Hz, physics at 1 kHz
        const control::ControlOutput u = control::lee_control(prm, gains, y, v_before);
        for (int sub = 0; sub < 2; ++sub) {
          model::rk4_step(prm, u.f_cmd, 0.001, 0.0, y);
          const double ex = capsule_excess(msg.p0, msg.p1, msg.radius, y.p);
          worst = std::max(worst, ex);
          worst_linear_cover = std::max(worst_linear_cover, ex + m.err_p);
        }
      }
      ++checks;
    }
    const control::ControlOutput u = control::lee_control(prm, gains, x, st.v);
    for (int sub = 0; sub < 2; ++sub) model::rk4_step(prm, u.f_cmd, 0.001, 0.0, x);
  }
  std::printf(
      "full loop from %d states: largest excess over the capsule %.2e m (μ_model = %.4f m; without it %.2e m)\n",
      checks, worst, m.err_p, worst_linear_cover);
  EXPECT_EQ(checks, 300);
  EXPECT_LE(worst, 0.0);
  EXPECT_LT((x.p - targets[3]).norm(), 0.1);  // the flight went somewhere: it reached the last target
}
