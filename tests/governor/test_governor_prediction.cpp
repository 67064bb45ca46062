// The trajectory DSM's prediction (docs/theory.md §3.5) against the real closed loop: the
// simulation's 500 Hz Lee controller over 1 kHz RK4 physics, with the reference frozen.
#include "core/governor/dsm_trajectory.h"
#include "core/governor/governor.h"
#include "core/governor/governor_model.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace derg;
using namespace derg::governor;

namespace {

struct Errors {
  double pos = 0.0;     // max position error over the horizon, m
  double thrust = 0.0;  // max error of the predicted minimum thrust margin, N (normalised units × half span)
  double ball = 0.0;    // error of max ‖p − v‖, m
};

Errors compare(double pred_dt, const model::QuadState& x0, const Vec3& v, bool print) {
  world::World world;
  model::VehicleParams prm;
  control::LeeGains gains;
  GovernorConfig cfg;
  cfg.dsm = DsmType::Trajectory;
  cfg.pred_dt = pred_dt;
  Error err;
  ModelPtr m = make_model(cfg, world, prm, gains, 0.1, err);
  EXPECT_TRUE(m) << err.message;
  m->pred.terminal = nullptr;  // full horizon, no early stop
  PredictionResult pr;
  predict_closed_loop(m->pred, x0, v, pr);
  // Real loop: controller every 2 ms, two 1 ms RK4 substeps.
  model::QuadState x = x0;
  double thrust_margin = 1e9, ball = 0.0, pos_err = 0.0;
  const int n = static_cast<int>(std::lround(cfg.pred_horizon / 0.002));
  for (int k = 0; k <= n; ++k) {
    const control::ControlOutput u = control::lee_control(prm, gains, x, v);
    thrust_margin =
        std::min(thrust_margin, std::min(m->T_max - u.thrust, u.thrust - m->T_min) / (0.5 * (m->T_max - m->T_min)));
    ball = std::max(ball, (x.p - v).norm());
    if (k == n) break;
    model::rk4_step(prm, u.f_cmd, 0.001, 0.0, x);
    model::rk4_step(prm, u.f_cmd, 0.001, 0.0, x);
  }
  pos_err = (x.p - pr.terminal.p).norm();
  // Compare the subsampled predicted points with a re-run at the matching times.
  {
    model::QuadState y = x0;
    const int every = std::max(1, (m->pred.steps + 1 + 31) / 32);
    int idx = 0;
    for (int k = 0; k <= n && idx < pr.n_pts; ++k) {
      const double t = k * 0.002;
      if (std::abs(t - idx * every * pred_dt) < 1e-9) {
        pos_err = std::max(pos_err, (y.p - pr.pts[idx]).norm());
        ++idx;
      }
      const control::ControlOutput u = control::lee_control(prm, gains, y, v);
      model::rk4_step(prm, u.f_cmd, 0.001, 0.0, y);
      model::rk4_step(prm, u.f_cmd, 0.001, 0.0, y);
    }
  }
  Errors e;
  e.pos = pos_err;
  e.thrust = std::abs(thrust_margin - pr.thrust_margin);
  e.ball = std::abs(ball - pr.ball_max);
  if (print)
    std::printf(
        "pred_dt %.4f: max position error %.4f m, thrust-margin error %.4f (real %.4f, pred %.4f), ball error %.4f m\n",
        pred_dt, e.pos, e.thrust, thrust_margin, pr.thrust_margin, e.ball);
  return e;
}

}  // namespace

TEST(Prediction, MatchesRealClosedLoop) {
  model::QuadState x0;
  x0.p = Vec3(0.0, 0.0, 1.0);
  x0.v = Vec3(0.4, -0.2, 0.1);
  x0.f = model::VehicleParams{}.hover_motors();
  const Vec3 v(0.35, 0.1, 1.2);  // a step of 0.4 m with initial velocity
  for (double dt : {0.02, 0.01, 0.005, 0.002}) compare(dt, x0, v, true);
  const Errors e = compare(0.01, x0, v, false);
  EXPECT_LT(e.pos, 0.01);
  EXPECT_LT(e.thrust, 0.05);
  EXPECT_LT(e.ball, 0.01);
  // An aggressive case: a 0.9 m step from rest, the thrust comes close to its limits.
  model::QuadState x1;
  x1.p = Vec3(0.0, 0.0, 1.0);
  x1.f = x0.f;
  const Vec3 v1(0.8, 0.0, 0.6);
  for (double dt : {0.02, 0.01, 0.005}) compare(dt, x1, v1, true);
  const Errors e1 = compare(0.01, x1, v1, false);
  EXPECT_LT(e1.pos, 0.02);
  EXPECT_LT(e1.thrust, 0.05);
}

TEST(Prediction, IsDeterministic) {
  world::World world;
  model::VehicleParams prm;
  control::LeeGains gains;
  GovernorConfig cfg;
  cfg.dsm = DsmType::Trajectory;
  Error err;
  ModelPtr m = make_model(cfg, world, prm, gains, 0.1, err);
  model::QuadState x0;
  x0.p = Vec3(0.1, 0.2, 1.0);
  x0.v = Vec3(1, 0, 0);
  PredictionResult a, b;
  predict_closed_loop(m->pred, x0, Vec3(0.5, 0.5, 1.5), a);
  predict_closed_loop(m->pred, x0, Vec3(0.5, 0.5, 1.5), b);
  EXPECT_EQ(a.terminal.p, b.terminal.p);
  EXPECT_EQ(a.thrust_margin, b.thrust_margin);
  EXPECT_EQ(a.tube.radius(), b.tube.radius());
}
