#include "core/baselines/dmpc.h"

#include "core/common/tick_clock.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace derg::baselines {

namespace {
constexpr double kTimeEps = 1e-9;  // s: an instant due at t counts at t − kTimeEps
constexpr double kNoAltitude = -1e9;
}  // namespace

Vec3 TrajectoryMsg::at(double t, double dt) const {
  if (p.empty()) return Vec3::Zero();
  const double s = (t - t0) / dt;
  if (s <= 0) return p.front();
  const auto k = static_cast<std::size_t>(s);
  if (k + 1 >= p.size()) return p.back();
  const double f = s - static_cast<double>(k);
  return (1.0 - f) * p[k] + f * p[k + 1];
}

Error DmpcConfig::validate() const {
  Error e = mpc.validate();
  std::string bad = e.message;
  char b[200];
  auto check = [&](bool ok, const char* name, double v, const char* range) {
    if (ok) return;
    std::snprintf(b, sizeof b, "%sdmpc.%s = %g (valid %s)", bad.empty() ? "" : "; ", name, v, range);
    bad += b;
  };
  check(solve_rate * mpc.dt >= 1.0 - 1e-9 && solve_rate <= 500, "solve_rate", solve_rate,
        "[1/mpc.dt, 500] Hz: at least one solve per prediction step");
  check(broadcast_rate > 0 && broadcast_rate <= solve_rate, "broadcast_rate", broadcast_rate, "(0, solve_rate] Hz");
  check(conflict_radius > 0 && conflict_radius <= 10, "conflict_radius", conflict_radius, "(0, 10] m");
  check(altitude_threshold > 0 && altitude_threshold <= 10, "altitude_threshold", altitude_threshold, "(0, 10] m");
  check(climb_correction >= 0 && climb_correction <= 10, "climb_correction", climb_correction, "[0, 10] m");
  check(scaling_inflation >= 0 && scaling_inflation <= 10, "scaling_inflation", scaling_inflation, "[0, 10] m");
  check(climb_steps >= 0 && climb_steps <= mpc.horizon, "climb_steps", climb_steps, "[0, mpc.horizon]");
  check(scale_end_steps >= 0 && scale_end_steps < scale_start_steps, "scale_end_steps", scale_end_steps,
        "[0, scale_start_steps)");
  check(scale_start_steps <= mpc.horizon, "scale_start_steps", scale_start_steps, "[1, mpc.horizon]");
  check(scale_min > 0 && scale_min <= 1, "scale_min", scale_min, "(0, 1]");
  check(altitude_decay >= 0 && altitude_decay <= 10, "altitude_decay", altitude_decay, "[0, 10] m/s");
  return bad.empty() ? Error{} : Error(bad);
}

PriorityDmpc::PriorityDmpc(const DmpcConfig& cfg) : cfg_(cfg) {}

std::unique_ptr<PriorityDmpc> PriorityDmpc::create(const DmpcConfig& cfg, int n, Error& err) {
  err = cfg.validate();
  if (!err && n < 1) err = Error("dmpc: at least one drone is needed, got " + std::to_string(n));
  if (err) return nullptr;
  std::unique_ptr<PriorityDmpc> d(new PriorityDmpc(cfg));
  for (int i = 0; i < n; ++i) {
    d->trk_.push_back(MpcTracker::create(cfg.mpc, err));
    if (err) return nullptr;
  }
  d->sent_.resize(static_cast<std::size_t>(n));
  d->info_.resize(static_cast<std::size_t>(n));
  d->plan_t0_.assign(static_cast<std::size_t>(n), 0.0);
  return d;
}

void PriorityDmpc::reset(const std::vector<model::QuadState>& x, double t) {
  for (std::size_t i = 0; i < trk_.size(); ++i) {
    trk_[i]->reset(x[i].p);
    sent_[i] = TrajectoryMsg{};
    info_[i] = DmpcAgentInfo{};
    plan_t0_[i] = t;
  }
  next_solve_ = next_broadcast_ = t;
  solves_ = 0;
}

void PriorityDmpc::solve_one(int i, double t, const model::QuadState& x, const Vec3& goal) {
  const std::uint64_t t0 = ticks_now();
  const auto ui = static_cast<std::size_t>(i);
  MpcTracker& trk = *trk_[ui];
  DmpcAgentInfo& info = info_[ui];
  const MpcConfig& m = cfg_.mpc;
  const int H = m.horizon;
  // Own prediction: the last plan, evaluated at this solve's horizon instants.
  TrajectoryMsg own;
  own.t0 = plan_t0_[ui];
  own.p = trk.plan();
  // Farther apart than this now, two drones cannot conflict within the horizon.
  const double reach = 2.0 * std::sqrt(3.0) * std::max(m.speed_max, m.ref_speed_max) * H * m.dt + cfg_.conflict_radius +
                       cfg_.scaling_inflation + cfg_.altitude_threshold;
  const Vec3 me0 = own.at(t, m.dt);
  double z_target = kNoAltitude;
  int first = -1;
  bool yield = false;
  const double r_scale = cfg_.conflict_radius + cfg_.scaling_inflation;
  for (std::size_t j = 0; j < sent_.size(); ++j) {
    if (j == ui || sent_[j].t0 < 0) continue;
    const TrajectoryMsg& o = sent_[j];
    if ((o.at(t, m.dt) - me0).norm() > reach) continue;
    const bool higher = j < ui;  // priority = index, 0 highest
    for (int k = 0; k <= H; ++k) {
      const double tk = t + k * m.dt;
      const Vec3 a = own.at(tk, m.dt), b = o.at(tk, m.dt);
      if (std::abs(a.z() - b.z()) >= cfg_.altitude_threshold) continue;
      const double dxy = std::hypot(a.x() - b.x(), a.y() - b.y());
      if (dxy < r_scale && (first < 0 || k < first)) first = k;
      if (higher && dxy < cfg_.conflict_radius && k <= cfg_.climb_steps) {
        z_target = std::max(z_target, b.z() + cfg_.climb_correction);
        yield = true;
      }
    }
  }
  // Altitude yield: climb above the higher-priority drone; with no conflict the raise decays.
  if (yield) {
    info.z_raised = z_target;
    ++info.yields;
  } else if (info.z_raised > kNoAltitude) {
    info.z_raised -= cfg_.altitude_decay / cfg_.solve_rate;
  }
  info.yielding = yield;
  info.first_conflict = first;
  // Speed scaling from the first inflated conflict.
  double scale = 1.0;
  if (first >= 0 && first < cfg_.scale_start_steps) {
    if (first <= cfg_.scale_end_steps) scale = cfg_.scale_min;
    else
      scale = cfg_.scale_min + (1.0 - cfg_.scale_min) * (first - cfg_.scale_end_steps) /
                                   static_cast<double>(cfg_.scale_start_steps - cfg_.scale_end_steps);
  }
  info.speed_scale = scale;
  Vec3 g = goal;
  g.z() = std::max(g.z(), info.z_raised);
  for (int k = 0; k < 3; ++k) g[k] = std::clamp(g[k], m.ws_min[k], m.ws_max[k]);
  trk.solve(x.p, x.v, g, scale);
  plan_t0_[ui] = t;
  info.solve_seconds += ticks_to_seconds(t0, ticks_now());
}

void PriorityDmpc::step(double t, double Ts, const std::vector<model::QuadState>& x, const std::vector<Vec3>& goals,
                        std::vector<Vec3>& refs) {
  const int n = num_agents();
  if (t >= next_solve_ - kTimeEps) {
#pragma omp parallel for schedule(static) if (n > 1)
    for (int i = 0; i < n; ++i) solve_one(i, t, x[static_cast<std::size_t>(i)], goals[static_cast<std::size_t>(i)]);
    ++solves_;
    next_solve_ += 1.0 / cfg_.solve_rate;
  }
  if (t >= next_broadcast_ - kTimeEps) {
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      sent_[ui].t0 = plan_t0_[ui];
      sent_[ui].p = trk_[ui]->plan();
    }
    next_broadcast_ += 1.0 / cfg_.broadcast_rate;
  }
  refs.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    refs[ui] = trk_[ui]->reference();
    trk_[ui]->advance(Ts);
  }
}

MpcStats PriorityDmpc::stats() const {
  MpcStats s;
  for (const auto& t : trk_) {
    s.qps += t->stats().qps;
    s.evaluations += t->stats().evaluations;
    s.relaxed += t->stats().relaxed;
    s.failed += t->stats().failed;
  }
  return s;
}

}  // namespace derg::baselines
