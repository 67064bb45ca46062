// Forward prediction of the nonlinear closed loop (docs/theory.md §3.5, §7).
#include "core/governor/dsm_trajectory.h"

#include <algorithm>
#include <cmath>

namespace derg::governor {

void predict_closed_loop(const PredictionSetup& s, const model::QuadState& x0, const Vec3& v, PredictionResult& out) {
  const model::VehicleParams& prm = *s.prm;
  const double floor_z = s.world->room.min.z();
  const double Ra = s.agent_radius;
  const double half_span = 0.5 * (s.T_max - s.T_min);
  out.thrust_margin = 1e9;
  out.plane_slack.fill(1e9);
  out.obstacle_slack = 1e9;
  out.ball_max = 0.0;
  out.tube.start(v, x0.p);
  out.n_pts = 0;
  model::QuadState x = x0;
  bool cleared = x.p.z() >= floor_z + Ra + s.floor_clear;
  const int every =
      std::max(1, (s.steps + 1 + static_cast<int>(out.pts.size()) - 1) / static_cast<int>(out.pts.size()));
  int k = 0;
  for (; k <= s.steps; ++k) {
    // Constraints at the predicted sample k (τ = k·dt).
    const control::ControlOutput u = control::primary_control(prm, *s.gains, x, v);
    const double tm = s.rotors ? (u.rotor_slack - s.rotor_margin) / s.rotor_half_span
                               : std::min(s.T_max - u.thrust, u.thrust - s.T_min) / half_span;
    out.thrust_margin = std::min(out.thrust_margin, tm);
    cleared = cleared || x.p.z() >= floor_z + Ra + s.floor_clear;
    for (int w = 0; w < 6; ++w) {
      if (w == 4 && !cleared) continue;
      out.plane_slack[w] = std::min(out.plane_slack[w], s.planes[w].n.dot(x.p) + s.planes[w].d - Ra);
    }
    for (const world::Cylinder& c : s.world->cylinders)
      out.obstacle_slack = std::min(out.obstacle_slack, std::hypot(x.p.x() - c.x, x.p.y() - c.y) - c.radius - Ra);
    out.ball_max = std::max(out.ball_max, (x.p - v).norm());
    out.tube.add(x.p);
    if (k % every == 0 && out.n_pts < static_cast<int>(out.pts.size())) out.pts[out.n_pts++] = x.p;
    if (k == s.steps) break;
    if (s.terminal && k > 0 && k % s.check_every == 0 && s.terminal(s.ctx, x, v) >= s.stop_margin) break;
    model::rk4_step(prm, u.f_cmd, s.dt, floor_z, x);
  }
  out.steps_run = std::min(k, s.steps);
  out.floor_ignored = !cleared;
  out.terminal = x;
}

}  // namespace derg::governor
