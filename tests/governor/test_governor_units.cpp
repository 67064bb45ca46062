// Unit tests of the governor's pieces: navigation field (§2), Lyapunov thresholds (§3.2),
// optimal P (§3.3), segment geometry (§7), and single update() properties (§11).
#include "core/common/rng.h"
#include "core/governor/dsm_lyapunov.h"
#include "core/governor/governor.h"
#include "core/governor/governor_model.h"
#include "core/governor/nav_field.h"
#include "core/governor/optimal_p.h"
#include "core/governor/tube_geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

using namespace derg;
using namespace derg::governor;

namespace {

double urand(std::uint64_t& k, double lo, double hi) { return lo + (hi - lo) * u01(hash_u64(12345, k++)); }
Vec3 vrand(std::uint64_t& k, double lo, double hi) {
  return Vec3(urand(k, lo, hi), urand(k, lo, hi), urand(k, lo, hi));
}

}  // namespace

// ---------------------------------------------------------------- navigation field (§2)

TEST(NavField, AttractionUnitAwayAndLinearInsideEta) {
  const double eta = 0.04;
  std::uint64_t k = 1;
  for (int i = 0; i < 200; ++i) {
    const Vec3 v = vrand(k, -2, 2), dir = vrand(k, -1, 1).normalized();
    const double dist = urand(k, 0.0, 3.0);
    const Vec3 r = v + dist * dir;
    const Vec3 a = nf_attraction(r, v, eta);
    if (dist > eta) EXPECT_NEAR(a.norm(), 1.0, 1e-12);
    else EXPECT_LT((a - (r - v) / eta).norm(), 1e-12);
    EXPECT_GT(a.dot(dir), -1e-12);
  }
  EXPECT_EQ(nf_attraction(Vec3(1, 2, 3), Vec3(1, 2, 3), eta), Vec3::Zero());  // v = r: no NaN
}

TEST(NavField, RepulsionRampIsOneAtDeltaZeroBeyondZeta) {
  const double zeta = 0.4, delta = 0.04;
  EXPECT_NEAR(nf_ramp(delta, zeta, delta), 1.0, 1e-15);
  EXPECT_EQ(nf_ramp(zeta, zeta, delta), 0.0);
  EXPECT_EQ(nf_ramp(1.0, zeta, delta), 0.0);
  EXPECT_GT(nf_ramp(0.0, zeta, delta), 1.0);
  EXPECT_NEAR(nf_ramp(0.5 * (zeta + delta), zeta, delta), 0.5, 1e-12);  // linear in between
  // The form with the reciprocal width (as the neighbour loop calls it) agrees to rounding.
  for (double s = -0.5; s < 1.0; s += 0.01)
    EXPECT_NEAR(nf_ramp_inv(s, zeta, 1.0 / (zeta - delta)), nf_ramp(s, zeta, delta), 1e-14) << s;
  EXPECT_EQ(nf_ramp_inv(zeta, zeta, 1.0 / (zeta - delta)), 0.0);
}

TEST(NavField, CirculationIsTangentAndCounterClockwise) {
  const Vec3 u = Vec3(1, 0, 0.3);
  const Vec3 t = nf_circulation_dir(u);
  EXPECT_NEAR(t.norm(), 1.0, 1e-12);
  EXPECT_NEAR(t.dot(Vec3(u.x(), u.y(), 0)), 0.0, 1e-12);
  EXPECT_GT(Vec3(u.x(), u.y(), 0).cross(t).z(), 0.0);  // counter-clockwise about +z
  EXPECT_EQ(nf_circulation_dir(Vec3(0, 0, 1)), Vec3::Zero());
}

// The agent circulation also works for a neighbour straight above or below (a column swapping
// heights): there it is horizontal, odd in u (the two agents slide apart in opposite senses),
// tangent, and it equals the roundabout term away from the poles.
TEST(NavField, AgentCirculationCoversVerticalPairs) {
  const Vec3 up = nf_agent_circulation_dir(Vec3(0, 0, 1));
  EXPECT_NEAR(up.norm(), 1.0, 1e-12);
  EXPECT_NEAR(up.z(), 0.0, 1e-12);
  EXPECT_NEAR((up + nf_agent_circulation_dir(Vec3(0, 0, -1))).norm(), 0.0, 1e-12);
  for (const Vec3& u : {Vec3(1, 0, 0.3), Vec3(0.2, -0.7, 0.4), Vec3(0.05, 0.02, 1.0), Vec3(-0.3, 0.1, -0.9)}) {
    const Vec3 t = nf_agent_circulation_dir(u);
    EXPECT_NEAR(t.dot(u.normalized()), 0.0, 1e-12) << u.transpose();
    EXPECT_LE(t.norm(), 1.0 + 1e-12);
    EXPECT_NEAR((t + nf_agent_circulation_dir(-u)).norm(), 0.0, 1e-12) << u.transpose();  // odd
  }
  const Vec3 low(0.9, 0.3, 0.2);  // |u_z|/‖u‖ below the blend band: the §2.4 term
  EXPECT_NEAR((nf_agent_circulation_dir(low) - nf_circulation_dir(low)).norm(), 0.0, 1e-12);
  // Continuous across the band edges (no switch that could make v chatter).
  for (double z : {kPoleBlend0, kPoleBlend1}) {
    const double h = std::sqrt(1.0 - z * z);
    const Vec3 a(h, 0.0, z - 1e-7), b(h, 0.0, z + 1e-7);
    EXPECT_LT((nf_agent_circulation_dir(a) - nf_agent_circulation_dir(b)).norm(), 1e-5);
  }
  // The scaled form (as the update calls it, with 1/‖u‖ computed alongside) is the same direction
  // at any length of u, on both sides of the band.
  std::uint64_t k = 3;
  for (int i = 0; i < 500; ++i) {
    Vec3 u = vrand(k, -1, 1);
    if (i % 2) u.head<2>() *= 0.1;  // steep: inside or beyond the blend band
    const double len = urand(k, 1e-3, 5.0);
    const Vec3 w = len * u.normalized();
    EXPECT_LT((nf_agent_circulation_dir_scaled(w, 1.0 / w.norm()) - nf_agent_circulation_dir(u)).norm(), 1e-12) << i;
  }
}

TEST(NavField, ProjectionRemovesInwardComponent) {
  // One constraint: the inward component is removed, the tangential kept.
  Vec3 rho(-0.7, 0.5, 0.1);
  const Vec3 n(1, 0, 0);
  EXPECT_TRUE(nf_project(rho, &n, 1));
  EXPECT_NEAR(rho.x(), 0.0, 1e-12);
  EXPECT_NEAR(rho.y(), 0.5, 1e-12);
  // Already pointing outward: unchanged.
  Vec3 ok(0.3, 0.2, 0);
  EXPECT_FALSE(nf_project(ok, &n, 1));
  EXPECT_EQ(ok, Vec3(0.3, 0.2, 0));
  // Two constraints (corner): result satisfies both.
  std::uint64_t k = 7;
  for (int i = 0; i < 500; ++i) {
    Vec3 nn[3] = {vrand(k, -1, 1).normalized(), vrand(k, -1, 1).normalized(), vrand(k, -1, 1).normalized()};
    Vec3 r = vrand(k, -2, 2);
    nf_project(r, nn, 3);
    for (const Vec3& q : nn) EXPECT_GE(r.dot(q), -1e-9);
  }
  // The result is the projection: the closest point of the cone. Reference: the closest of all
  // feasible candidates (ρ, every face projection, every edge-line projection, the apex), for 1
  // to 7 random normals, including coplanar sets (a horizontal ring of neighbours, as in a crowded
  // layer, where the cone is a vertical line); and no random feasible point is closer.
  int changed = 0, apex = 0, line = 0;
  for (int i = 0; i < 3000; ++i) {
    const int m = 1 + i % 7;
    std::vector<Vec3> nn(m);
    for (auto& q : nn) {
      q = vrand(k, -1, 1);
      if (i % 3 == 0) q.z() = 0.0;  // coplanar normals
      q *= urand(k, 0.5, 2.0);      // not unit
    }
    const Vec3 r0 = vrand(k, -2, 2);
    Vec3 r = r0;
    changed += nf_project(r, nn.data(), m);
    apex += r.isZero(0.0) && !r0.isZero(0.0);
    auto feasible = [&](const Vec3& c) {
      for (const Vec3& q : nn)
        if (c.dot(q) < -1e-9) return false;
      return true;
    };
    ASSERT_TRUE(feasible(r)) << i;
    std::vector<Vec3> cand{r0, Vec3::Zero()};
    for (const Vec3& q : nn) cand.push_back(r0 - (r0.dot(q) / q.squaredNorm()) * q);
    for (int a = 0; a < m; ++a)
      for (int b = a + 1; b < m; ++b) {
        const Vec3 d = nn[a].cross(nn[b]);
        if (d.squaredNorm() > 1e-12) cand.push_back((r0.dot(d) / d.squaredNorm()) * d);
      }
    double best = 1e9;
    Vec3 best_c = Vec3::Zero();
    for (const Vec3& c : cand)
      if (feasible(c) && (c - r0).norm() < best) {
        best = (c - r0).norm();
        best_c = c;
      }
    EXPECT_LT((r - best_c).norm(), 1e-9) << i << " m=" << m << " exact " << r.transpose() << " best "
                                         << best_c.transpose();
    line += i % 3 == 0 && !r.isZero(0.0) && std::abs(r.x()) + std::abs(r.y()) < 1e-12 && r != r0;
    for (int t = 0; t < 50; ++t) {
      const Vec3 q = vrand(k, -2, 2);
      if (feasible(q)) {
        EXPECT_GE((q - r0).norm(), (r - r0).norm() - 1e-12) << i;
      }
    }
  }
  EXPECT_GT(changed, 1000);
  EXPECT_GT(apex, 50);
  EXPECT_GT(line, 50);
  // Opposite constraints (squeezed): only motion in the common tangent plane survives.
  Vec3 s(0.4, 0.3, 0.0);
  const Vec3 opp[2] = {Vec3(1, 0, 0), Vec3(-1, 0, 0)};
  nf_project(s, opp, 2);
  EXPECT_NEAR(s.x(), 0.0, 1e-9);
}

// ---------------------------------------------------------------- Lyapunov thresholds (§3.2)

TEST(Lyapunov, WorkedCheckNumbersOfSection3_2) {
  // k_p=7, k_d=4, ε=0.5, m=0.033, T_max=0.48 N ⇒ (T_max−mg)/m = 4.735, Γ_T = 0.697, Γ_a(0.2) = 0.220.
  const double kp = 7, kd = 4, eps = 0.5, mass = 0.033, Tmax = 0.48;
  const double a = (Tmax - mass * 9.81) / mass;
  EXPECT_NEAR(a, 4.735, 5e-4);
  LyapFamily f;
  const Eigen::Matrix2d P = traditional_p(kp, kd, eps);
  f.set(P, P);
  const Vec3 KP = Vec3::Constant(kp), KD = Vec3::Constant(kd);
  const double gT = gamma_thrust(f, KP, KD, a);
  EXPECT_NEAR(gT, 0.697, 5e-4);
  // Closed form of the table: ½ a² (k_p + ε(1−ε)k_d²)/(k_p² + k_d²(k_p + εk_d² − 2εk_p)).
  const double closed =
      0.5 * a * a * (kp + eps * (1 - eps) * kd * kd) / (kp * kp + kd * kd * (kp + eps * kd * kd - 2 * eps * kp));
  EXPECT_NEAR(gT, closed, 1e-12);
  EXPECT_NEAR(gamma_ball(f, 0.2), 0.220, 5e-4);
  EXPECT_NEAR(gamma_ball(f, 0.2), 0.5 * (kp + eps * (1 - eps) * kd * kd) * 0.04, 1e-12);
  // At rest the thrust set allows a jump of √(Γ_T/P₁₁) = 0.30 m; the ideal is a/k_p = 0.68 m.
  EXPECT_NEAR(std::sqrt(gT / P(0, 0)), 0.30, 5e-3);
  EXPECT_NEAR(a / kp, 0.68, 5e-3);
}

// Brute force: the maximum of the constrained quantity over the boundary V = Γ equals the bound.
TEST(Lyapunov, ClosedFormGammaMatchesBruteForceMaximum) {
  const Vec3 KP(7, 7, 9), KD(4, 4, 5);  // different z gains: per-axis P
  for (int type = 0; type < 2; ++type) {
    LyapFamily f;
    if (type == 0) f.set(traditional_p(7, 4, 0.5), traditional_p(9, 5, 0.5));
    else f.set(optimal_p(7, 4, {7, 4}, 0.5).P, optimal_p(9, 5, {9, 5}, 0.5).P);
    const double a_max = 7.0, gT = gamma_thrust(f, KP, KD, a_max);
    const Vec3 n = Vec3(0.3, -0.5, 0.8).normalized();
    const double slack = 0.25, gP = gamma_plane(f, n, slack);
    double best_a = 0.0, best_n = 0.0;
    std::uint64_t k = 99 + type;
    Eigen::Matrix<double, 6, 6> P6 = Eigen::Matrix<double, 6, 6>::Zero();
    for (int ax = 0; ax < 3; ++ax) P6.block<2, 2>(2 * ax, 2 * ax) = f.P[ax];
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(P6);
    const Eigen::Matrix<double, 6, 6> L = llt.matrixL();
    for (int i = 0; i < 400000; ++i) {
      // Random point on the unit sphere mapped onto the ellipsoid xᵀP x = Γ: x = L⁻ᵀ y.
      Eigen::Matrix<double, 6, 1> y;
      for (int j = 0; j < 6; ++j) y[j] = standard_normal(hash_u64(5, k), hash_u64(6, k)), ++k;
      y.normalize();
      const Eigen::Matrix<double, 6, 1> x = L.transpose().triangularView<Eigen::Upper>().solve(y);
      Vec3 e, ed;
      for (int ax = 0; ax < 3; ++ax) e[ax] = x[2 * ax], ed[ax] = x[2 * ax + 1];
      ASSERT_NEAR(f.value(e, ed), 1.0, 1e-9);
      best_a = std::max(best_a, std::sqrt(gT) * (KP.cwiseProduct(e) + KD.cwiseProduct(ed)).norm());
      best_n = std::max(best_n, -std::sqrt(gP) * n.dot(e));
    }
    EXPECT_LE(best_a, a_max * (1 + 1e-9));
    EXPECT_GT(best_a, a_max * 0.97);  // the bound is attained (up to sampling)
    EXPECT_LE(best_n, slack * (1 + 1e-9));
    EXPECT_GT(best_n, slack * 0.97);
    EXPECT_NEAR(f.reach_dir(gP, n), slack, 1e-12);
  }
}

// ---------------------------------------------------------------- optimal P (§3.3)

TEST(OptimalP, ReproducesDocFiguresOfMeritForKp3Kd2) {
  const Eigen::Vector2d w(3, 2);
  // Traditional P, ε = 0.5: 21.25 (thrust), 1.25 (ball).
  EXPECT_NEAR(p_merit(traditional_p(3, 2, 0.5), w), 21.25, 1e-9);
  EXPECT_NEAR(p_merit(traditional_p(3, 2, 0.5), {1, 0}), 1.25, 1e-9);
  // The code's offline matrix (§3.3): 9.42, and it is a Lyapunov matrix.
  Eigen::Matrix2d Pc;
  Pc << 0.7248, 0.4240, 0.4240, 0.3510;
  EXPECT_NEAR(p_merit(Pc, w), 9.42, 0.01);
  EXPECT_LT(lyapunov_residual(3, 2, Pc, 0.0), 0.0);
  // Our optimum approaches the infimum k_p² = 9 as μ → 0, is below the code's P for small μ,
  // and is a strict Lyapunov matrix with decay μ.
  for (double mu : {1e-4, 0.01, 0.1, 0.5, 1.0}) {
    const OptimalP o = optimal_p(3, 2, w, mu);
    ASSERT_TRUE(o.ok) << mu;
    EXPECT_GE(o.merit, 9.0 - 1e-9);
    EXPECT_LE(o.merit, 21.25);
    EXPECT_NEAR(o.P(0, 0), 1.0, 1e-15);
    EXPECT_LT(lyapunov_residual(3, 2, o.P, 0.0), 0.0) << mu;
    EXPECT_LE(lyapunov_residual(3, 2, o.P, mu), 1e-9) << mu;
    EXPECT_NEAR(p_merit(o.P, w), o.merit, 1e-9);
    std::printf("kp=3 kd=2 mu=%.4g: thrust merit %.4f (traditional 21.25), P = [1 %.4f; %.4f %.4f]\n", mu, o.merit,
                o.P(0, 1), o.P(0, 1), o.P(1, 1));
  }
  EXPECT_LT(optimal_p(3, 2, w, 1e-4).merit, 9.05);
  EXPECT_LT(optimal_p(3, 2, w, 0.01).merit, 9.42);
  const OptimalP ball = optimal_p(3, 2, {1, 0}, 1e-3);
  EXPECT_LT(ball.merit, 1.03);  // infimum 1, traditional 1.25, code 1.0225
  EXPECT_GE(ball.merit, 1.0 - 1e-12);
}

// Brute force over a grid of P = [[1,b],[b,c]]: no feasible grid point beats the optimum.
TEST(OptimalP, NoGridPointBeatsTheOptimum) {
  for (const auto& kg : {std::pair{7.0, 4.0}, std::pair{3.0, 2.0}, std::pair{9.0, 7.0}}) {
    const double kp = kg.first, kd = kg.second, mu = 0.5;
    for (const Eigen::Vector2d& w : {Eigen::Vector2d(kp, kd), Eigen::Vector2d(1, 0)}) {
      const OptimalP o = optimal_p(kp, kd, w, mu);
      ASSERT_TRUE(o.ok);
      double best = 1e300;
      for (int i = 0; i <= 600; ++i)
        for (int j = 0; j <= 600; ++j) {
          const double b = -1.0 + 3.0 * i / 600.0, c = 1e-3 + 3.0 * j / 600.0;
          if (c <= b * b) continue;
          Eigen::Matrix2d P;
          P << 1, b, b, c;
          if (lyapunov_residual(kp, kd, P, mu) > 0.0) continue;
          best = std::min(best, p_merit(P, w));
        }
      EXPECT_LE(o.merit, best + 1e-9) << kp << " " << kd;
      EXPECT_GT(o.merit, best - 0.02 * best) << kp << " " << kd;  // grid is near the optimum
    }
  }
}

TEST(OptimalP, CrazyflieGainsGiveLargerAtRestMargin) {
  // k_p = 7, k_d = 4: at-rest allowed error (√(Γ/P₁₁) for unit margin) larger than traditional.
  const Eigen::Vector2d w(7, 4);
  const double trad = p_merit(traditional_p(7, 4, 0.5), w);
  const OptimalP o = optimal_p(7, 4, w, 0.5);
  ASSERT_TRUE(o.ok);
  std::printf("kp=7 kd=4 mu=0.5: thrust merit %.3f vs traditional %.3f (infimum 49): at-rest jump x%.2f\n", o.merit,
              trad, std::sqrt(trad / o.merit));
  EXPECT_LT(o.merit, 0.5 * trad);
  EXPECT_LT(o.merit, 60.0);
}

// ---------------------------------------------------------------- segment geometry (§7)

TEST(Tubes, SegmentDistanceMatchesBruteForce) {
  std::uint64_t k = 3;
  for (int i = 0; i < 3000; ++i) {
    Vec3 a0 = vrand(k, -1, 1), a1 = vrand(k, -1, 1), b0 = vrand(k, -1, 1), b1 = vrand(k, -1, 1);
    const int kind = i % 6;
    if (kind == 1) a1 = a0;                                               // point vs segment
    if (kind == 2) b1 = b0;                                               // segment vs point
    if (kind == 3) a1 = a0, b1 = b0;                                      // two points
    if (kind == 4) b1 = b0 + (a1 - a0) * urand(k, -2, 2);                 // parallel
    if (kind == 5) b0 = a0 + 0.5 * (a1 - a0), b1 = a0 + 2.0 * (a1 - a0);  // collinear overlapping
    const SegmentPair sp = closest_segments(a0, a1, b0, b1);
    double best = 1e9;
    for (int s = 0; s <= 400; ++s) {
      const Vec3 p = a0 + (s / 400.0) * (a1 - a0);
      Vec3 q;
      closest_on_segment(b0, b1, p, &q);
      best = std::min(best, (p - q).norm());
    }
    EXPECT_LE(sp.dist, best + 1e-9) << i;
    EXPECT_GT(sp.dist, best - 2e-3 * (a1 - a0).norm() - 1e-9) << i;
    EXPECT_NEAR((sp.qb - sp.qa).norm(), sp.dist, 1e-12);
    EXPECT_GE(sp.s, 0.0);
    EXPECT_LE(sp.s, 1.0);
    EXPECT_GE(sp.t, 0.0);
    EXPECT_LE(sp.t, 1.0);
  }
}

TEST(Tubes, TubeContainsEveryPoint) {
  std::uint64_t k = 11;
  for (int i = 0; i < 100; ++i) {
    const Vec3 v = vrand(k, -1, 1), p = (i % 5 == 0) ? v : vrand(k, -1, 1);
    TubeBuilder tb;
    tb.start(v, p);
    std::vector<Vec3> pts;
    for (int j = 0; j < 50; ++j) pts.push_back(vrand(k, -1.5, 1.5)), tb.add(pts.back());
    for (const Vec3& x : pts) {
      Vec3 q;
      closest_on_segment(tb.p0(), tb.p1(), x, &q);
      EXPECT_LE((x - q).norm(), tb.radius() + 1e-12);
    }
  }
}

// ---------------------------------------------------------------- update() (§1, §11)

namespace {

struct Fixture {
  world::World world;
  model::VehicleParams prm;
  control::LeeGains gains;
  ModelPtr make(GovernorConfig c) {
    Error err;
    ModelPtr m = make_model(c, world, prm, gains, 0.1, err);
    EXPECT_TRUE(m) << err.message;
    return m;
  }
};

model::QuadState hover(const Vec3& p) {
  model::QuadState s;
  s.p = p;
  s.f = model::VehicleParams{}.hover_motors();
  return s;
}

// The unit tests of the sphere protocol's pair terms are written for fixed spheres of 0.2 m
// (docs/theory.md §6.1); the adaptive spheres of §6.4 have tests of their own below.
GovernorConfig cfg_of(int dsm, int proto) {
  GovernorConfig c;
  c.dsm = static_cast<DsmType>(dsm);
  c.protocol = static_cast<Protocol>(proto);
  c.sphere_adaptive = false;
  c.sphere_radius = 0.2;
  return c;
}

}  // namespace

TEST(Update, ValidationNamesTheField) {
  Fixture f;
  Error err;
  GovernorConfig c;
  c.delta_w = 0.5;  // > zeta_w
  EXPECT_FALSE(make_model(c, f.world, f.prm, f.gains, 0.1, err));
  EXPECT_NE(err.message.find("delta_w"), std::string::npos) << err.message;
  c = GovernorConfig{};
  c.kappa = -1;
  EXPECT_FALSE(make_model(c, f.world, f.prm, f.gains, 0.1, err));
  EXPECT_NE(err.message.find("kappa"), std::string::npos) << err.message;
  c = GovernorConfig{};
  c.motor_torque_reserve = 0.073;  // T_min = 0.292 N > weight 0.284 N
  EXPECT_FALSE(make_model(c, f.world, f.prm, f.gains, 0.1, err));
  EXPECT_NE(err.message.find("motor_torque_reserve"), std::string::npos) << err.message;
  c = GovernorConfig{};
  c.pred_horizon = 10;
  c.pred_dt = 0.001;
  EXPECT_FALSE(make_model(c, f.world, f.prm, f.gains, 0.1, err));
  EXPECT_NE(err.message.find("pred_horizon"), std::string::npos) << err.message;
  c = GovernorConfig{};
  c.lyap_decay = 100;
  EXPECT_FALSE(make_model(c, f.world, f.prm, f.gains, 0.1, err));
  EXPECT_NE(err.message.find("lyap_decay"), std::string::npos) << err.message;
}

TEST(Update, StartsAtPositionMovesTowardTargetAndStaysFiniteAtTarget) {
  Fixture f;
  for (int dsm = 0; dsm < 3; ++dsm)
    for (int proto = 0; proto < 2; ++proto) {
      ModelPtr m = f.make(cfg_of(dsm, proto));
      State st;
      const model::QuadState x = hover(Vec3(0, 0, 1));
      Input in;
      in.x = &x;
      in.r = Vec3(1, 0, 1);
      Diagnostics d;
      update(*m, st, in, &d);
      EXPECT_TRUE(st.started);
      EXPECT_GT(st.v.x(), 0.0);                        // moved toward r from the start position
      EXPECT_LT((st.v - Vec3(0, 0, 1)).norm(), 0.01);  // by at most Ts·κ·ρ_max
      EXPECT_GT(d.delta, 0.0);
      EXPECT_EQ(st.last_msg.sender, 0);
      // v = r exactly: no NaN, no motion.
      State s2;
      reset(*m, s2, Vec3(0, 0, 1));
      in.r = Vec3(0, 0, 1);
      update(*m, s2, in, &d);
      EXPECT_TRUE(s2.v.allFinite());
      EXPECT_LT((s2.v - Vec3(0, 0, 1)).norm(), 1e-12);
    }
}

TEST(Update, NegativeMarginFreezesReferenceNeverReverses) {
  Fixture f;
  for (int dsm = 0; dsm < 3; ++dsm) {
    ModelPtr m = f.make(cfg_of(dsm, 1));
    State st;
    reset(*m, st, Vec3(0, 0, 1));
    model::QuadState x = hover(Vec3(0, 0, 1));
    x.v = Vec3(8, 0, 0);  // far outside every certified set
    Input in;
    in.x = &x;
    in.r = Vec3(-1, 0, 1);
    Diagnostics d;
    update(*m, st, in, &d);
    EXPECT_LT(d.dsm[d.active], 0.0);
    EXPECT_EQ(d.delta, 0.0);
    EXPECT_EQ(st.v, Vec3(0, 0, 1));
  }
}

TEST(Update, TargetClampedIntoRoomMinusMargin) {
  Fixture f;
  GovernorConfig c;
  c.model_margin_auto = false;
  c.model_margin = 0.055;  // a position margin μ_p (docs/robustness.md §5)
  ModelPtr m = f.make(c);
  State st;
  const model::QuadState x = hover(Vec3(0, 0, 1));
  Input in;
  in.x = &x;
  in.r = Vec3(5, -7, 9);
  Diagnostics d;
  update(*m, st, in, &d);
  // R + δ_w, and the position margin μ_p.
  const double marg = 0.1 + GovernorConfig{}.delta_w + m->err_p;
  EXPECT_GT(m->err_p, 0.05);
  EXPECT_NEAR(d.r_clamped.x(), 2.0 - marg, 1e-12);
  EXPECT_NEAR(d.r_clamped.y(), -2.0 + marg, 1e-12);
  EXPECT_NEAR(d.r_clamped.z(), 2.5 - marg, 1e-12);
  // The default model-gap cover: the box shrinks by its margin at rest, the cover's floor.
  ModelPtr md = f.make(GovernorConfig{});
  State sd;
  Diagnostics dd;
  update(*md, sd, in, &dd);
  EXPECT_EQ(md->err_p, model_gap_cover(GovernorConfig{}.kappa * GovernorConfig{}.rho_max, f.prm.motor_tau,
                                       GovernorConfig{}.protocol)
                           ->floor);
  EXPECT_NEAR(dd.r_clamped.x(), 2.0 - (0.1 + GovernorConfig{}.delta_w + md->err_p), 1e-12);
}

// The model-gap cover (docs/robustness.md §5 "Cover"), on by default: μ_model(x) = floor +
// min(margin − floor, γ·s(x)). At rest the broadcast radius and every wall margin carry the floor
// only; a moving state carries more, never above the largest margin; and along the linear loop
// with v frozen the state part never grows (s is the loop's energy norm), so no term it enters
// can fall on that account.
TEST(ModelMargin, TheCoverIsItsFloorAtRestAndDoesNotGrowAlongTheLinearLoop) {
  Fixture f;
  for (const Protocol proto : {Protocol::Spheres, Protocol::Tubes}) {
    GovernorConfig c;
    c.protocol = proto;
    const ModelGapCover* cover = model_gap_cover(c.kappa * c.rho_max, f.prm.motor_tau, proto);
    ASSERT_NE(cover, nullptr);
    const ModelGapCover& cv = *cover;
    ModelPtr m = f.make(c);
    ASSERT_TRUE(c.model_margin_auto);
    EXPECT_EQ(m->err_p, cv.floor);
    EXPECT_NEAR(m->gap_cap, cv.margin - cv.floor, 1e-15);
    EXPECT_EQ(m->gap_gamma, cv.gamma);
    // At rest: the broadcast radius is the floor (tubes: a point of radius μ_p; adaptive spheres
    // the same).
    State st;
    const model::QuadState x0 = hover(Vec3(0, 0, 1));
    reset(*m, st, x0.p);
    Input in;
    in.x = &x0;
    in.r = x0.p;
    update(*m, st, in, nullptr);
    EXPECT_NEAR(st.last_msg.radius, cv.floor, 1e-12);
    // Moving at 1 m/s through the reference: the cover's largest margin (γ·s ≥ γ/√k_p > cap).
    model::QuadState x1 = hover(Vec3(0, 0, 1));
    x1.v = Vec3(1.0, 0.0, 0.0);
    EXPECT_NEAR(gap_margin(*m, x1.p - x0.p, x1.v), m->gap_cap, 1e-15);
  }
  // Along the linear loop from random states, v frozen: the state part never grows.
  GovernorConfig c;
  ModelPtr m = f.make(c);
  std::mt19937_64 gen(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  double worst_growth = 0.0;
  for (int k = 0; k < 200; ++k) {
    Vec3 e(n01(gen), n01(gen), n01(gen)), ed(n01(gen), n01(gen), n01(gen));
    e *= 0.1;
    ed *= 0.3;
    double prev = gap_margin(*m, e, ed);
    EXPECT_LE(prev, m->gap_cap);
    for (int i = 0; i < 3000; ++i) {  // 3 s, RK4 at 1 ms
      auto acc = [&](const Vec3& p, const Vec3& v) -> Vec3 { return -m->kp.cwiseProduct(p) - m->kd.cwiseProduct(v); };
      const double h = 0.001;
      const Vec3 a1 = acc(e, ed), p2 = e + 0.5 * h * ed, v2 = ed + 0.5 * h * a1, a2 = acc(p2, v2);
      const Vec3 p3 = e + 0.5 * h * v2, v3 = ed + 0.5 * h * a2, a3 = acc(p3, v3);
      const Vec3 p4 = e + h * v3, v4 = ed + h * a3, a4 = acc(p4, v4);
      e += h / 6.0 * (ed + 2.0 * v2 + 2.0 * v3 + v4);
      ed += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
      const double now = gap_margin(*m, e, ed);
      worst_growth = std::max(worst_growth, now - prev);
      prev = now;
    }
  }
  EXPECT_LE(worst_growth, 1e-12);
}

TEST(Update, CoincidentNeighboursSeparateDeterministically) {
  Fixture f;
  for (int proto = 0; proto < 2; ++proto) {
    ModelPtr m = f.make(cfg_of(1, proto));
    const model::QuadState x = hover(Vec3(0, 0, 1));
    State s0, s1;
    reset(*m, s0, x.p);
    reset(*m, s1, x.p);
    Message m0 = s0.last_msg, m1 = s1.last_msg;
    m0.sender = 0, m1.sender = 1, m0.stamp = m1.stamp = 0.0;
    Input in;
    in.x = &x;
    in.r = x.p;
    in.t = 0.002;
    in.id = 0;
    in.inbox = std::span<const Message>(&m1, 1);
    update(*m, s0, in, nullptr);
    in.id = 1;
    in.inbox = std::span<const Message>(&m0, 1);
    update(*m, s1, in, nullptr);
    EXPECT_TRUE(s0.v.allFinite() && s1.v.allFinite());
    if (proto == 0) {
      EXPECT_LT(s0.v.x(), 0.0);  // spheres: opposite, deterministic directions
      EXPECT_GT(s1.v.x(), 0.0);
    } else {
      EXPECT_EQ(s0.v, x.p);  // tubes overlap: the pair DSM is negative, both references freeze
      EXPECT_EQ(s1.v, x.p);
    }
  }
}

TEST(Update, LandedAgentTakesOff) {
  Fixture f;
  for (int dsm = 0; dsm < 3; ++dsm)
    for (int proto = 0; proto < 2; ++proto) {
      ModelPtr m = f.make(cfg_of(dsm, proto));
      State st;
      model::QuadState x;
      x.p = Vec3(0.5, 0.5, 0.0);
      x.landed = true;
      reset(*m, st, x.p);
      Input in;
      in.x = &x;
      in.r = Vec3(0.5, 0.5, 1.0);
      Diagnostics d;
      for (int i = 0; i < 20; ++i) update(*m, st, in, &d);
      EXPECT_TRUE(d.floor_ignored);
      EXPECT_GT(st.v.z(), 0.02) << dsm << proto;  // the reference rises although the body is on the floor
      EXPECT_GT(d.nf[kNfWalls].z(), 1.0);         // floor repulsion inside the δ layer
    }
}

TEST(Update, StaleNearbyNeighbourFreezes) {
  Fixture f;
  GovernorConfig c = cfg_of(1, 0);
  c.neighbour_timeout = 0.1;
  ModelPtr m = f.make(c);
  const model::QuadState x = hover(Vec3(0, 0, 1));
  State st;
  reset(*m, st, x.p);
  Message nb;
  nb.sender = 1;
  nb.v = nb.p0 = nb.p1 = nb.p = Vec3(0.9, 0, 1);
  nb.radius = c.sphere_radius;
  Input in;
  in.x = &x;
  in.r = Vec3(-1, 0, 1);
  in.inbox = std::span<const Message>(&nb, 1);
  Diagnostics d;
  nb.stamp = 0.0;
  in.t = 0.05;  // fresh
  update(*m, st, in, &d);
  EXPECT_GT(d.delta, 0.0);
  EXPECT_EQ(d.n_stale, 0);
  reset(*m, st, x.p);
  in.t = 0.2;  // older than the timeout and within the influence region
  update(*m, st, in, &d);
  EXPECT_EQ(d.n_stale, 1);
  EXPECT_EQ(d.dsm[kDsmStale], 0.0);
  EXPECT_EQ(d.delta, 0.0);
  EXPECT_EQ(st.v, x.p);
}

TEST(Update, DelayInflatesTheSeparation) {
  Fixture f;
  ModelPtr m = f.make(cfg_of(1, 0));
  const model::QuadState x = hover(Vec3(0, 0, 1));
  State st;
  reset(*m, st, x.p);
  Message nb;
  nb.sender = 1;
  nb.v = nb.p0 = nb.p1 = nb.p = Vec3(1.0, 0, 1);
  nb.stamp = 0.0;
  Input in;
  in.x = &x;
  in.r = x.p;
  in.inbox = std::span<const Message>(&nb, 1);
  Diagnostics d0, d1;
  in.t = 0.002;
  update(*m, st, in, &d0);
  reset(*m, st, x.p);
  in.t = 0.052;
  update(*m, st, in, &d1);
  EXPECT_NEAR(d0.min_agent_slack - d1.min_agent_slack, m->u_max * 0.05, 1e-9);
}

// Adaptive spheres (§6.4): an agent at rest broadcasts a sphere of (almost) zero radius; the
// neighbour's radius is taken as grown by (neighbour_growth − 1)·u_max·(age + Ts), capped at S, on
// top of the reference's own u_max·(age + Ts); the pair DSM κ·g/ℓ acts.
// The sliding agent field (docs/theory.md §2.6) against the classic one (§2.4) for one update
// with a hovering neighbour on the x axis, inside its δ layer, and the target at `target`.
struct FieldPair {
  Diagnostics repulsive, sliding;
};
FieldPair field_pair(const Vec3& target) {
  Fixture f;
  FieldPair out;
  for (AgentField field : {AgentField::Repulsive, AgentField::Sliding}) {
    GovernorConfig c = cfg_of(1, 0);
    c.agent_field = field;
    ModelPtr m = f.make(c);
    const model::QuadState x = hover(Vec3(0, 0, 1));
    State st;
    reset(*m, st, x.p);
    Message nb;
    nb.sender = 1;
    nb.v = nb.p0 = nb.p1 = nb.p = Vec3(0.62, 0, 1);  // slack ≈ 0.015 m < δ_a: ramp > 1
    nb.stamp = 0.0;
    Input in;
    in.x = &x;
    in.r = target;
    in.t = 0.0;
    in.inbox = std::span<const Message>(&nb, 1);
    update(*m, st, in, field == AgentField::Sliding ? &out.sliding : &out.repulsive);
  }
  return out;
}

// A neighbour straight in the way of a target beyond it: the classic field leaves only the
// circulation α_a (the agent waits); the sliding one turns the whole attraction round it, and
// pushes no more into the neighbour than the classic one.
TEST(NavField, SlidingTurnsAHeadOnBlockIntoMotionRoundTheNeighbour) {
  const FieldPair p = field_pair(Vec3(2.5, 0, 1));
  ASSERT_LT(p.repulsive.min_agent_slack, 0.03);
  const double side_r = Vec3(0, p.repulsive.rho.y(), p.repulsive.rho.z()).norm();
  const double side_s = Vec3(0, p.sliding.rho.y(), p.sliding.rho.z()).norm();
  EXPECT_LT(side_r, 0.2) << p.repulsive.rho.transpose();
  EXPECT_GT(side_s, 0.9) << p.sliding.rho.transpose();
  EXPECT_LE(p.sliding.rho.x(), p.repulsive.rho.x() + 1e-12);
  EXPECT_LE(p.sliding.rho.x(), 0.0);  // never towards the neighbour inside its δ layer
  EXPECT_LT(p.sliding.v.y(), 0.0);    // c(n): counter-clockwise round the neighbour, seen from above
  EXPECT_EQ(p.sliding.nf[kNfAttraction], p.repulsive.nf[kNfAttraction]);
}

// A neighbour sitting on the target: nothing to go round, so the sliding field is the classic
// one exactly (the agent stops in front instead of circling the neighbour).
TEST(NavField, SlidingWaitsForANeighbourOnTheTarget) {
  const FieldPair p = field_pair(Vec3(0.62, 0, 1));
  EXPECT_EQ(p.sliding.rho, p.repulsive.rho);
  EXPECT_EQ(p.sliding.v, p.repulsive.v);
}

TEST(Update, AdaptiveSpheresInflateTheNeighboursRadiusWithAge) {
  Fixture f;
  GovernorConfig c = cfg_of(1, 0);
  c.sphere_adaptive = true;
  c.sphere_radius = 0.4;
  c.zeta_a = 0.3;               // the neighbour, 0.28 m of slack away, within reach
  c.model_margin_auto = false;  // the formulas below are those without a position margin (μ_p = 0)
  ModelPtr m = f.make(c);
  const model::QuadState x = hover(Vec3(0, 0, 1));
  State st;
  reset(*m, st, x.p);
  Message nb;
  nb.sender = 1;
  nb.v = nb.p0 = nb.p1 = nb.p = Vec3(0.5, 0, 1);
  nb.radius = 0.01;
  nb.stamp = 0.0;
  Input in;
  in.x = &x;
  in.r = x.p;
  in.inbox = std::span<const Message>(&nb, 1);
  Diagnostics d0, d1, d2;
  in.t = 0.002;
  update(*m, st, in, &d0);
  EXPECT_EQ(st.last_msg.radius, 0.0);  // at rest on its reference: the level ball is a point
  const double grow = c.neighbour_growth * m->u_max;
  // g = 0.5 − 2R − (0 + 0.01 + (growth − 1)·infl) − infl, infl = u_max·(age + Ts)
  EXPECT_NEAR(d0.min_agent_slack, 0.5 - 0.2 - 0.01 - grow * (0.002 + in.Ts), 1e-12);
  EXPECT_NEAR(d0.dsm[kDsmAgents], c.kappa * d0.min_agent_slack / c.dsm_length, 1e-12);
  reset(*m, st, x.p);
  in.t = 0.022;
  update(*m, st, in, &d1);
  EXPECT_NEAR(d0.min_agent_slack - d1.min_agent_slack, grow * 0.02, 1e-12);
  // Long ago: the neighbour's radius is taken at its cap S.
  reset(*m, st, x.p);
  in.t = 0.5;
  update(*m, st, in, &d2);
  EXPECT_NEAR(d2.min_agent_slack, 0.5 - 0.2 - c.sphere_radius - m->u_max * (0.5 + in.Ts), 1e-12);
  // A fixed sphere would count 2S: the adaptive slack is never smaller.
  EXPECT_GT(d0.min_agent_slack, 0.5 - 0.2 - 2 * c.sphere_radius - m->u_max * (0.002 + in.Ts));
}

// A moving agent's adaptive sphere is its level ball, never beyond S, and it holds the position.
TEST(Update, AdaptiveSphereRadiusIsTheLevelBallCappedAtS) {
  Fixture f;
  GovernorConfig c = cfg_of(1, 0);
  c.sphere_adaptive = true;
  c.sphere_radius = 0.4;
  c.model_margin_auto = false;  // the formulas below are those without a position margin (μ_p = 0)
  ModelPtr m = f.make(c);
  std::uint64_t k = 5;
  int capped = 0, inside = 0;
  for (int trial = 0; trial < 200; ++trial) {
    model::QuadState x = hover(Vec3(0, 0, 1.2) + vrand(k, -0.5, 0.5));
    x.v = vrand(k, -1.0, 1.0);
    State st;
    reset(*m, st, Vec3(0, 0, 1.2));
    Input in;
    in.x = &x;
    in.r = Vec3(1, 0, 1.2);
    in.t = 0.002;
    update(*m, st, in, nullptr);
    const double r = st.last_msg.radius;
    EXPECT_LE(r, c.sphere_radius);
    EXPECT_GE(r, 0.0);
    if (r == c.sphere_radius) ++capped;
    else {
      ++inside;
      EXPECT_GE(r + 1e-12, (x.p - Vec3(0, 0, 1.2)).norm());  // the ball holds the drone
    }
  }
  EXPECT_GT(capped, 10);
  EXPECT_GT(inside, 10);
}

TEST(Update, AgentMetricOptions) {
  Fixture f;
  // Two agents stacked vertically 0.5 m apart: with the Euclidean metric they are 0.5 m apart,
  // xy-only they coincide (more conservative), z-scaling 2 counts 0.25 m.
  const model::QuadState x = hover(Vec3(0, 0, 1));
  Message nb;
  nb.sender = 1;
  nb.stamp = 0.0;
  nb.v = nb.p = nb.p0 = nb.p1 = Vec3(0, 0, 1.5);
  Input in;
  in.x = &x;
  in.r = x.p;
  in.t = 0.0;
  in.inbox = std::span<const Message>(&nb, 1);
  double slack[3];
  for (int k = 0; k < 3; ++k) {
    GovernorConfig c = cfg_of(1, 0);
    c.agent_xy_only = (k == 1);
    c.agent_z_scale = (k == 2) ? 2.0 : 1.0;
    ModelPtr m = f.make(c);
    State st;
    reset(*m, st, x.p);
    Diagnostics d;
    update(*m, st, in, &d);
    slack[k] = d.min_agent_slack + 2 * 0.1 + 2 * c.sphere_radius + m->u_max * in.Ts;  // metric distance
  }
  EXPECT_NEAR(slack[0], 0.5, 1e-9);
  EXPECT_NEAR(slack[1], 0.0, 1e-9);
  EXPECT_NEAR(slack[2], 0.25, 1e-9);
}

TEST(Update, AnisotropicGainsUseLevelBall) {
  Fixture f;
  f.gains.kp_z = 9.0;
  f.gains.kd_z = 5.0;
  for (int dsm = 0; dsm < 3; ++dsm) {
    ModelPtr m = f.make(cfg_of(dsm, 1));
    EXPECT_FALSE(m->isotropic);
    State st;
    model::QuadState x = hover(Vec3(0, 0, 1));
    x.v = Vec3(0.2, 0.0, 0.1);
    reset(*m, st, Vec3(-0.1, 0, 1));
    Input in;
    in.x = &x;
    in.r = Vec3(1, 0, 1);
    Diagnostics d;
    update(*m, st, in, &d);
    EXPECT_TRUE(st.v.allFinite());
    // The broadcast object contains the current position.
    Vec3 q;
    closest_on_segment(st.last_msg.p0, st.last_msg.p1, x.p, &q);
    EXPECT_LE((q - x.p).norm(), st.last_msg.radius + 1e-9) << dsm;
  }
}

TEST(Update, NonFiniteInputFreezes) {
  Fixture f;
  ModelPtr m = f.make(GovernorConfig{});
  State st;
  reset(*m, st, Vec3(0, 0, 1));
  model::QuadState x = hover(Vec3(0, 0, 1));
  x.v = Vec3(std::nan(""), 0, 0);
  Input in;
  in.x = &x;
  in.r = Vec3(1, 0, 1);
  Diagnostics d;
  update(*m, st, in, &d);
  EXPECT_EQ(st.v, Vec3(0, 0, 1));
  EXPECT_EQ(d.delta, 0.0);
}

// neighbour_can_act (used by the channel to deliver only what matters): a neighbour it rejects
// leaves the update unchanged but for the neighbour diagnostics, with every DSM type and metric;
// one it accepts and that sits inside ζ_a does change it; with tubes it accepts everything.
TEST(Update, ANeighbourThatCannotActLeavesTheUpdateUnchanged) {
  Fixture f;
  std::uint64_t k = 77;
  int rejected = 0, acting = 0;
  for (int dsm = 0; dsm < 3; ++dsm)
    for (int metric = 0; metric < 3; ++metric) {
      GovernorConfig c = cfg_of(dsm, 0);
      c.agent_xy_only = metric == 1;
      c.agent_z_scale = metric == 2 ? 2.0 : 1.0;
      ModelPtr m = f.make(c);
      for (int trial = 0; trial < 60; ++trial) {
        model::QuadState x = hover(Vec3(0, 0, 1.2) + vrand(k, -0.1, 0.1));
        x.v = vrand(k, -0.5, 0.5);
        State st;
        reset(*m, st, Vec3(0, 0, 1.2));
        Message nb;
        nb.sender = 1;
        nb.stamp = urand(k, 0.0, 0.02);
        nb.v = nb.p = nb.p0 = nb.p1 = Vec3(0, 0, 1.2) + vrand(k, -1.1, 1.1);
        nb.radius = c.sphere_radius;
        Input in;
        in.x = &x;
        in.r = Vec3(0.4, -0.3, 1.0);
        in.t = 0.02;
        State st_with = st, st_without = st;
        Diagnostics dw, dn;
        in.inbox = std::span<const Message>(&nb, 1);
        update(*m, st_with, in, &dw);
        in.inbox = {};
        update(*m, st_without, in, &dn);
        const bool can = neighbour_can_act(*m, st.v, nb.v, nb.stamp, in.t, in.Ts, false);
        if (!can) {
          ++rejected;
          EXPECT_EQ(st_with.v, st_without.v) << dsm << metric << trial;
          EXPECT_EQ(dw.rho, dn.rho);
          EXPECT_GT(dw.min_agent_slack, c.zeta_a);
        } else if (dw.min_agent_slack < c.zeta_a - 0.01) {
          ++acting;
          EXPECT_NE(dw.nf[kNfAgents], dn.nf[kNfAgents]) << dsm << metric << trial;
        }
        // The boundary itself: accepted exactly when the update's slack is within ζ_a.
        EXPECT_EQ(can, dw.min_agent_slack <= c.zeta_a + 1e-9) << dw.min_agent_slack;
      }
    }
  EXPECT_GT(rejected, 50);
  EXPECT_GT(acting, 50);
  // Tubes: the own tube of the next update is not known in advance, so nothing is filtered.
  ModelPtr mt = f.make(cfg_of(1, 1));
  EXPECT_TRUE(neighbour_can_act(*mt, Vec3(0, 0, 1), Vec3(5, 0, 1), 0.0, 0.0, 0.002, false));
  // A lossy channel widens what is delivered by the closing distance of the time to hear it.
  ModelPtr ms = f.make(cfg_of(1, 0));
  const double d = 2 * 0.1 + 2 * 0.2 + ms->u_max * 0.002 + ms->cfg.zeta_a;  // slack exactly ζ_a
  EXPECT_TRUE(neighbour_can_act(*ms, Vec3(0, 0, 1), Vec3(d - 1e-6, 0, 1), 0.0, 0.0, 0.002, false));
  EXPECT_FALSE(neighbour_can_act(*ms, Vec3(0, 0, 1), Vec3(d + 1e-6, 0, 1), 0.0, 0.0, 0.002, false));
  EXPECT_TRUE(neighbour_can_act(*ms, Vec3(0, 0, 1), Vec3(d + 0.05, 0, 1), 0.0, 0.0, 0.002, true));
}

// Tubes under a Lyapunov DSM (equal gains): the own-set term is a Lipschitz function of the state,
// also where ‖e‖ → 0 with ė ≠ 0 (docs/theory.md §7, the capsule axis that maximises V_∥). An axis
// along e/‖e‖ turned by 90° there and made the term jump by κ·P₂₂‖ė‖²/Γ_tube within 1e-6 m.
// The invariance DSM's polygon capsule (§7 "Polygon capsule": half the smallest width of a
// polygon that moves Lipschitz with the state) likewise.
TEST(Update, CapsuleOwnSetIsLipschitzAcrossTheAxisSwitch) {
  for (const DsmType dsm : {DsmType::Lyapunov, DsmType::Invariance}) {
    SCOPED_TRACE(dsm == DsmType::Lyapunov ? "lyapunov" : "invariance");
    Fixture f;
    for (const bool cover : {false, true}) {
      SCOPED_TRACE(cover ? "model-gap cover on" : "model-gap cover off");
      GovernorConfig c;
      c.dsm = dsm;
      c.protocol = Protocol::Tubes;
      c.model_margin_auto = cover;
      ModelPtr m = f.make(c);
      const Vec3 v0(0, 0, 1), a = Vec3::UnitX(), b(0.0, 0.3, 0.1);  // e along x through 0, ė across it
      const int n = 2001;
      const double span = 2e-4, ds = span / (n - 1);
      double prev = 0.0, max_jump = 0.0, lo = 1e9, hi = -1e9;
      for (int k = 0; k < n; ++k) {
        const double s = -0.5 * span + k * ds;
        State st;
        reset(*m, st, v0);
        model::QuadState x = hover(v0 + s * a);
        x.v = b;
        Input in;
        in.x = &x;
        in.r = v0;
        Diagnostics d;
        update(*m, st, in, &d);
        const double own = d.dsm[kDsmOwnSet];
        ASSERT_TRUE(std::isfinite(own));
        if (k > 0) max_jump = std::max(max_jump, std::abs(own - prev));
        prev = own;
        lo = std::min(lo, own);
        hi = std::max(hi, own);
      }
      EXPECT_LT(max_jump, 1e-6);  // changes of order ds, not a jump
      // Without the cover the term is flat to 1e-5 across the span. The cover's state part
      // min(cap, γ·s) adds a Lipschitz change: the radius moves by ≤ γ·span, the term κ(1 − q²) by
      // ≤ 2κγ·span/(S⊥_max − μ_p).
      const double lip = cover ? 2.0 * c.kappa * m->gap_gamma * span / (c.tube_radius_max - m->err_p) : 0.0;
      EXPECT_LT(hi - lo, 1e-5 + lip);
    }
  }
}

// The capsule of a curved motion holds the positions of the linear loop with v frozen (the
// level-set capsule and the invariance DSM's polygon capsule, §7).
TEST(Update, CapsuleOfACurvedMotionHoldsTheFuturePositions) {
  for (const DsmType dsm : {DsmType::Lyapunov, DsmType::Invariance}) {
    SCOPED_TRACE(dsm == DsmType::Lyapunov ? "lyapunov" : "invariance");
    Fixture f;
    GovernorConfig c;
    c.dsm = dsm;
    c.protocol = Protocol::Tubes;
    ModelPtr m = f.make(c);
    const double kp = f.gains.kp_xy, kd = f.gains.kd_xy;
    for (const auto& [e0, ed0] : {std::pair{Vec3(0.05, 0.0, 0.0), Vec3(0.0, 0.3, 0.0)},
                                  std::pair{Vec3(0.02, 0.03, -0.01), Vec3(-0.2, 0.1, 0.25)},
                                  std::pair{Vec3(0.0, 0.0, 0.0), Vec3(0.1, 0.1, 0.0)}}) {
      const Vec3 v0(0, 0, 1);
      State st;
      reset(*m, st, v0);
      model::QuadState x = hover(v0 + e0);
      x.v = ed0;
      Input in;
      in.x = &x;
      in.r = v0;
      update(*m, st, in, nullptr);
      // The capsule of that update is the object of this step's message (around the previous v).
      const Vec3 p0 = st.last_msg.p0, p1 = st.last_msg.p1;
      const double rad = st.last_msg.radius;
      Vec3 e = e0, ed = ed0;
      const double dt = 1e-4;
      double worst = -1e9;
      for (int k = 0; k < 60000; ++k) {
        const Vec3 p = v0 + e;
        const Vec3 d = p1 - p0;
        const double t = d.squaredNorm() > 0 ? std::clamp((p - p0).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
        worst = std::max(worst, (p - (p0 + t * d)).norm() - rad);
        const Vec3 acc = -kp * e - kd * ed;
        ed += dt * acc;
        e += dt * ed;
      }
      EXPECT_LE(worst, 1e-4) << e0.transpose() << " / " << ed0.transpose();
    }
  }
}
