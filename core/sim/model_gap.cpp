// The model gap: the full closed loop against the linear model (model_gap.h, docs/robustness.md §5).
#include "core/sim/model_gap.h"

#include "core/control/lee_controller.h"
#include "core/governor/governor_model.h"
#include "core/governor/tube_geometry.h"
#include "core/model/quadrotor.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace derg::sim {

const double kThrustAxisAllowance = 0.2;

void flag_inner_loop(const control::ControlOutput& u, const model::VehicleParams& prm, double torque_reserve, double t,
                     AgentRecord& rec) {
  const bool flying = !rec.landed && !rec.motors_off;
  rec.torque_share = flying ? u.torque_share : 0.0;
  rec.axis_angle = flying ? u.axis_angle : 0.0;
  rec.torque_reserve_exceeded = flying && u.torque_share > torque_reserve;
  if (prm.type == model::VehicleType::Hexrotor) {
    // The hexrotor's force is not tied to its body axis (docs/theory.md §16.2): the linear model
    // is exact until a rotor's command leaves [f_min, f_max], which this flag then reports.
    rec.thrust_axis_exceeded = flying && u.rotor_slack < 0.0;
  } else {
    const double along = u.f_cmd.sum() * std::cos(u.axis_angle);
    rec.thrust_axis_exceeded =
        flying && (u.axis_angle > kThrustAxisAllowance || along < 4.0 * (prm.f_min + torque_reserve));
  }
  if (rec.torque_reserve_exceeded || rec.thrust_axis_exceeded) rec.inner_flag_t = t;
}

namespace {

constexpr int kDirs = 262;  // directions of the wall-row excess: ±x, ±y, ±z and a 256-point Fibonacci sphere

// One axis-wise state of the linear model p̈ = −k_p (p − v) − k_d ṗ.
struct Linear {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero();
};

// Advances the linear model by dt with the reference held, one classical RK4 step.
void linear_step(const Vec3& kp, const Vec3& kd, const Vec3& ref, double dt, Linear& x) {
  auto acc = [&](const Vec3& p, const Vec3& v) -> Vec3 { return -kp.cwiseProduct(p - ref) - kd.cwiseProduct(v); };
  const Vec3 a1 = acc(x.p, x.v);
  const Vec3 p2 = x.p + 0.5 * dt * x.v, v2 = x.v + 0.5 * dt * a1;
  const Vec3 a2 = acc(p2, v2);
  const Vec3 p3 = x.p + 0.5 * dt * v2, v3 = x.v + 0.5 * dt * a2;
  const Vec3 a3 = acc(p3, v3);
  const Vec3 p4 = x.p + dt * v3, v4 = x.v + dt * a3;
  const Vec3 a4 = acc(p4, v4);
  x.p += dt / 6.0 * (x.v + 2.0 * v2 + 2.0 * v3 + v4);
  x.v += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

}  // namespace

ModelGapResult measure_model_gap(const SimConfig& base, const ModelGapManoeuvre& m, const ModelGapOptions& o) {
  SimConfig cfg = base;
  AgentSetup a = base.agents.front();
  a.p0 = m.start;
  a.landed = false;
  cfg.agents.assign(1, a);
  Simulation sim(cfg);
  const double dt = 1.0 / cfg.control_rate;
  const int sub = static_cast<int>(std::lround(cfg.physics_rate / cfg.control_rate));
  const double dtp = dt / sub;
  const auto steps = static_cast<std::size_t>(std::ceil(m.duration / dt - 1e-9));

  // The flight: the true state before each step and the reference the controller tracked in it.
  ModelGapResult out;
  std::vector<model::QuadState> x(steps + 1);
  std::vector<Vec3> ref(steps);
  std::size_t next = 0;
  x[0] = sim.states().front();
  for (std::size_t k = 0; k < steps; ++k) {
    while (next < m.targets.size() && m.targets[next].first <= sim.time() + 1e-12)
      sim.set_target(0, m.targets[next++].second);
    sim.step();
    const AgentRecord& r = sim.record().agents.front();
    x[k + 1] = sim.states().front();
    ref[k] = r.v;
    out.torque_share_max = std::max(out.torque_share_max, r.torque_share);
    out.axis_angle_max = std::max(out.axis_angle_max, r.axis_angle);
    out.speed_max = std::max(out.speed_max, r.vel.norm());
    if (k > 0) out.ref_speed_max = std::max(out.ref_speed_max, (ref[k] - ref[k - 1]).norm() / dt);
    out.torque_flags += r.torque_reserve_exceeded;
    out.axis_flags += r.thrust_axis_exceeded;
    out.saturated_steps += r.saturated;
  }
  out.violations = sim.violation_count();

  const Vec3 kp(cfg.gains.kp_xy, cfg.gains.kp_xy, cfg.gains.kp_z);
  const Vec3 kd(cfg.gains.kd_xy, cfg.gains.kd_xy, cfg.gains.kd_z);
  const auto window = static_cast<std::size_t>(std::lround(o.horizon / dt));
  const auto every = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(o.restart_every / dt)));
  double worst = -1.0;
  for (std::size_t k0 = 0; k0 < steps; k0 += every) {
    const std::size_t k1 = std::min(steps, k0 + window);
    ModelGapResult::Window win;
    win.t0 = static_cast<double>(k0) * dt;
    win.scale = governor::gap_scale(x[k0].p - ref[k0], x[k0].v, kp);
    // Moving reference: the governor's references, the flown positions.
    Linear lin{x[k0].p, x[k0].v};
    for (std::size_t k = k0; k < k1; ++k) {
      for (int s = 0; s < sub; ++s) linear_step(kp, kd, ref[k], dtp, lin);
      const double d = (lin.p - x[k + 1].p).norm();
      out.moving = std::max(out.moving, d);
      win.moving = std::max(win.moving, d);
      if (d > worst) {
        worst = d;
        out.worst_at = static_cast<double>(k0) * dt;
      }
    }
    if (!o.frozen) {
      out.windows.push_back(win);
      continue;
    }
    // Frozen reference: the full loop from a copy of the true state, no floor (free space).
    model::QuadState q = x[k0];
    q.landed = false;
    Linear fl{x[k0].p, x[k0].v};
    const Vec3 v = ref[k0];
    const model::VehicleParams& prm = cfg.agents.front().params;
    // The certified sets from the window's start: the broadcast object (an update from that state
    // with the reference held at v builds it) and the reaches along directions.
    const governor::Model& gm = sim.governor_model();
    governor::State gst;
    governor::reset(gm, gst, v);
    {
      governor::Input in;
      in.x = &x[k0];
      in.r = v;
      in.Ts = dt;
      governor::update(gm, gst, in, nullptr);
    }
    const governor::Message own = gst.last_msg;
    const Vec3 e0 = x[k0].p - v, ed0 = x[k0].v;
    const double ball0 = governor::certified_ball(gm, e0, ed0);
    std::array<Vec3, kDirs> dirs;
    std::array<double, kDirs> reach0, along;
    for (int j = 0; j < kDirs; ++j) {
      if (j < 6) {
        dirs[j] = Vec3::Zero();
        dirs[j][j / 2] = j % 2 ? -1.0 : 1.0;
      } else {
        const int i = j - 6, n = kDirs - 6;
        const double z = 1.0 - 2.0 * (i + 0.5) / n, rr = std::sqrt(1.0 - z * z), a = i * 2.399963229728653;
        dirs[j] = Vec3(rr * std::cos(a), rr * std::sin(a), z);
      }
      reach0[j] = governor::certified_reach(gm, e0, ed0, dirs[j]);
      along[j] = -1e9;
    }
    // The coarse prediction: one controller evaluation and one RK4 step per pred_dt.
    model::QuadState pq = q;
    const bool pred_every = o.pred_dt > 0.0;
    double pred_t = 0.0;  // time the prediction has reached, s
    for (std::size_t k = 0; k < window; ++k) {
      const control::ControlOutput u = control::primary_control(prm, cfg.gains, q, v);
      for (int s = 0; s < sub; ++s) {
        model::rk4_step(prm, u.f_cmd, dtp, -1e6, q);
        linear_step(kp, kd, v, dtp, fl);
      }
      // Compare the prediction at its own samples (every pred_dt) with the real loop there.
      if (pred_every > 0) {
        const double t_real = static_cast<double>(k + 1) * dt;
        while (pred_t + o.pred_dt <= t_real + 1e-9) {
          const control::ControlOutput pu = control::primary_control(prm, cfg.gains, pq, v);
          model::rk4_step(prm, pu.f_cmd, o.pred_dt, -1e6, pq);
          pred_t += o.pred_dt;
        }
        if (std::abs(pred_t - t_real) < 1e-9) out.prediction = std::max(out.prediction, (pq.p - q.p).norm());
      }
      const Vec3 ef = q.p - v;
      for (int j = 0; j < kDirs; ++j) along[j] = std::max(along[j], dirs[j].dot(ef));
      win.ball_excess = std::max(win.ball_excess, ef.norm() - ball0);
      Vec3 on_axis;
      governor::closest_on_segment(own.p0, own.p1, q.p, &on_axis);
      win.own_excess = std::max(win.own_excess, (q.p - on_axis).norm() - own.radius);
      const double d = (fl.p - q.p).norm();
      out.frozen = std::max(out.frozen, d);
      win.frozen = std::max(win.frozen, d);
      if (d > worst) {
        worst = d;
        out.worst_at = static_cast<double>(k0) * dt;
      }
    }
    for (int j = 0; j < kDirs; ++j) win.dir_excess = std::max(win.dir_excess, along[j] - reach0[j]);
    out.windows.push_back(win);
  }
  return out;
}

std::vector<ModelGapManoeuvre> envelope_manoeuvres() {
  std::vector<ModelGapManoeuvre> v;
  auto add = [&](const char* name, Vec3 start, std::vector<std::pair<double, Vec3>> t, double dur) {
    ModelGapManoeuvre m;
    m.name = name;
    m.start = start;
    m.targets = std::move(t);
    m.duration = dur;
    v.push_back(std::move(m));
  };
  // Long jumps: the reference runs at its full speed, then stops at the target.
  add("jump x 3 m", {-1.5, 0.0, 1.25}, {{0.0, {1.5, 0.0, 1.25}}}, 5.0);
  add("jump z 1.8 m", {0.0, 0.0, 0.3}, {{0.0, {0.0, 0.0, 2.1}}, {3.0, {0.0, 0.0, 0.3}}}, 6.0);
  add("jump diagonal", {-1.5, -1.5, 0.4}, {{0.0, {1.5, 1.5, 2.0}}}, 5.0);
  // Diagonal reversals at full speed: the target flips while the drone is at its fastest.
  add("diagonal reversal", {-1.5, -1.5, 1.25},
      {{0.0, {1.5, 1.5, 1.25}}, {1.0, {-1.5, -1.5, 1.25}}, {2.2, {1.5, 1.5, 1.25}}, {3.4, {-1.5, -1.5, 1.25}}}, 6.0);
  add("diagonal reversal 3-D", {-1.5, -1.5, 0.4},
      {{0.0, {1.5, 1.5, 2.1}}, {1.0, {-1.5, -1.5, 0.4}}, {2.2, {1.5, 1.5, 2.1}}}, 5.0);
  // Zigzag: reversals every 0.4 s, before the drone settles.
  std::vector<std::pair<double, Vec3>> zz;
  for (int i = 0; i < 12; ++i) zz.emplace_back(0.4 * i, Vec3(i % 2 ? -1.0 : 1.0, i % 2 ? 1.0 : -1.0, 1.25));
  add("zigzag 0.4 s", {0.0, 0.0, 1.25}, zz, 6.0);
  // Short steps: 0.2 m and 0.5 m along a diagonal.
  add("steps 0.2 / 0.5 m", {0.0, 0.0, 1.25},
      {{0.0, {0.2, 0.0, 1.25}}, {1.5, {0.2, 0.2, 1.45}}, {3.0, {-0.3, -0.2, 1.25}}}, 5.0);
  return v;
}

}  // namespace derg::sim
