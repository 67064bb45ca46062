// The swarm simulation's fixed-step loop (docs/architecture.md "One step, as data").
#include "core/sim/simulation.h"

#include "core/common/rng.h"
#include "core/common/tick_clock.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace derg::sim {

namespace {

// Stream identifiers for the counter-based random numbers.
constexpr std::uint64_t kNoiseStream = 0x6E6F697365ull;  // "noise"
constexpr std::uint64_t kLossStream = 0x6C6F7373ull;     // "loss"

// Neighbour radius used for the nearest-agent metric in step records, m.
constexpr double kNearestRadius = 0.5;

// Below this many agents the loops run on one thread (a parallel region costs more than it saves).
constexpr int kParallelMin = 32;

// Calls fn(j) for every agent j != i with ‖p_j − p_i‖ ≤ radius, in increasing j: from the
// neighbour list (list_start/list, valid for this radius), or with the naive O(N²) loop
// (benchmarks compare the two).
template <class Fn>
void for_each_neighbour(bool brute, const std::vector<int>& list_start, const std::vector<int>& list,
                        const std::vector<Vec3>& pts, int i, double radius, Fn&& fn) {
  const double r2 = radius * radius;
  const Vec3& pi = pts[i];
  if (!brute) {
    for (int s = list_start[i]; s < list_start[i + 1]; ++s) {
      const int j = list[s];
      if ((pts[j] - pi).squaredNorm() <= r2) fn(j);
    }
    return;
  }
  const int n = static_cast<int>(pts.size());
  for (int j = 0; j < n; ++j)
    if (j != i && (pts[j] - pi).squaredNorm() <= r2) fn(j);
}

// Extra reach of the neighbour list beyond the radius asked for, m: a list built with radius
// r + skin stays valid until agents have moved (skin)/2 (about 25 steps at 2 m/s).
double list_skin(double r) { return 0.1 + 0.1 * r; }

Quat yaw_quat(double yaw) { return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())); }

}  // namespace

bool landing_column_clear(const Vec3& ref, double top, double agent_radius, int self,
                          std::span<const governor::Message* const> msgs) {
  const Eigen::Vector2d c = ref.head<2>();
  // Horizontal distance from the column to the part of segment [a, b] below `top` (none: 1e9).
  auto dist_below = [&](const Vec3& a, const Vec3& b) {
    Vec3 lo = a, hi = b;
    if (lo.z() > hi.z()) std::swap(lo, hi);
    if (lo.z() >= top) return 1e9;
    if (hi.z() > top) hi = lo + (hi - lo) * ((top - lo.z()) / (hi.z() - lo.z()));
    const Eigen::Vector2d p = lo.head<2>(), d = (hi - lo).head<2>();
    const double dd = d.squaredNorm();
    const double t = dd > 1e-18 ? std::clamp((c - p).dot(d) / dd, 0.0, 1.0) : 0.0;
    return (p + t * d - c).norm();
  };
  for (const governor::Message* mp : msgs) {
    const governor::Message& m = *mp;
    if (m.sender == self || m.sender < 0) continue;
    const double need = 2.0 * agent_radius + std::max(0.0, m.radius) + 0.05;
    if (dist_below(m.p, m.p) < need || dist_below(m.v, m.v) < need || dist_below(m.p0, m.p1) < need) return false;
  }
  return true;
}

Simulation::Simulation(SimConfig cfg) : cfg_(std::move(cfg)) {
  if (const std::string e = cfg_.validate(); !e.empty()) throw std::invalid_argument(e);
  dt_control_ = 1.0 / cfg_.control_rate;
  substeps_ = static_cast<int>(std::lround(cfg_.physics_rate / cfg_.control_rate));
  dt_physics_ = dt_control_ / substeps_;
  std::string err;
  gov_model_ = governor::make_model(cfg_.governor, cfg_.world, cfg_.agents.front().params,
                                    cfg_.gains, cfg_.agent_radius, err);
  if (!gov_model_) throw std::invalid_argument("governor: " + err);
  reset();
}

Simulation::~Simulation() = default;

std::string Simulation::set_governor_config(const governor::GovernorConfig& g) {
  std::string err;
  governor::ModelPtr m =
      governor::make_model(g, cfg_.world, cfg_.agents.front().params, cfg_.gains, cfg_.agent_radius, err);
  if (!m) return err;
  gov_model_ = std::move(m);
  cfg_.governor = g;
  redeliver_ = true;  // which messages can act depends on the configuration
  return {};
}

bool Simulation::emergency_stop(int agent) {
  if (agent < 0 || agent >= num_agents()) return false;
  mode_[static_cast<std::size_t>(agent)] = static_cast<std::uint8_t>(FlightMode::Disarmed);
  touchdown_z_[static_cast<std::size_t>(agent)] = std::nan("");
  return true;
}

bool Simulation::land(int agent) {
  if (agent < 0 || agent >= num_agents()) return false;
  const auto i = static_cast<std::size_t>(agent);
  if (mode_[i] != static_cast<std::uint8_t>(FlightMode::Flying)) return true;
  const Vec3 v = gov_[i].started ? gov_[i].v : states_[i].p;
  land_point_[i] = Vec3(v.x(), v.y(), cfg_.world.room.min.z());
  targets_[i] = land_point_[i];
  touchdown_z_[i] = std::nan("");
  mode_[i] = static_cast<std::uint8_t>(FlightMode::Landing);
  return true;
}

bool Simulation::arm(int agent) {
  if (agent < 0 || agent >= num_agents()) return false;
  const auto i = static_cast<std::size_t>(agent);
  if (mode_[i] == static_cast<std::uint8_t>(FlightMode::Flying)) return true;
  mode_[i] = static_cast<std::uint8_t>(FlightMode::Flying);
  touchdown_z_[i] = std::nan("");
  targets_[i] = states_[i].p;
  governor::reset(*gov_model_, gov_[i], states_[i].p);
  gov_[i].last_msg.sender = agent;
  gov_[i].last_msg.stamp = time();
  redeliver_ = true;  // its inbox was chosen for its old reference
  return true;
}

void Simulation::reset() {
  const std::size_t n = cfg_.agents.size();
  const double floor_z = cfg_.world.room.min.z();
  states_.assign(n, model::QuadState{});
  targets_.resize(n);
  gov_.assign(n, governor::State{});
  ctrl_.assign(n, control::ControlOutput{});
  ref_.assign(n, Vec3::Zero());
  floor_cleared_.assign(n, 2);
  mode_.assign(n, static_cast<std::uint8_t>(FlightMode::Flying));
  land_point_.assign(n, Vec3::Zero());
  touchdown_z_.assign(n, std::nan(""));
  stall_target_.assign(n, Vec3::Constant(std::nan("")));
  stall_best_.assign(n, 0.0);
  stall_since_.assign(n, 0.0);
  pair_flag_.assign(n, 0);
  a_max_ = 0.0;
  for (const AgentSetup& a : cfg_.agents)
    a_max_ = std::max(a_max_, 4.0 * a.params.f_max / a.params.mass + a.params.gravity);
  for (std::size_t i = 0; i < n; ++i) {
    const AgentSetup& a = cfg_.agents[i];
    model::QuadState& s = states_[i];
    s.p = a.p0;
    s.q = yaw_quat(a.yaw0);
    if (a.landed) {
      s.p.z() = floor_z;
      s.landed = true;
      floor_cleared_[i] = 0;
    } else {
      s.f = Vec4::Constant(a.params.hover_thrust_per_motor());
    }
    targets_[i] = s.p;
    governor::reset(*gov_model_, gov_[i], s.p);
  }
  measured_ = states_;
  // The channel: a ring of delay + 2 steps of broadcasts, and one inbox per receiver.
  delay_steps_ = static_cast<int>(std::lround(cfg_.channel.delay / dt_control_));
  sent_.assign(static_cast<std::size_t>(delay_steps_) + 2, std::vector<governor::Message>(n));
  sent_key_.assign(sent_.size(), std::vector<InboxKey>(n, InboxKey{-1, -1.0}));
  for (int b = 0; b < 2; ++b) {
    inbox_[b].assign(n, {});
    inbox_key_[b].assign(n, {});
    held_[b].assign(n, {});
  }
  box_ = 0;
  inbox_copy_.assign(n, {});
  inbox_copy_at_.assign(n, 0);
  ++deliveries_;  // copies made by inbox() before the reset are out of date
  positions_.resize(n);
  pos_list_.radius = ref_list_.radius = -1.0;  // agents moved: the lists are rebuilt at their first use
  step_count_ = 0;
  violations_total_ = 0;
  record_ = StepRecord{};
  record_.agents.resize(n);
  // Seed every inbox with the initial references, as if all agents had broadcast at t = 0.
  for (std::size_t i = 0; i < n; ++i) {
    governor::Message& m = gov_[i].last_msg;
    m.sender = static_cast<int>(i);
    m.stamp = 0.0;
    m.v = m.p = m.p0 = m.p1 = gov_[i].v;
  }
  redeliver_ = false;
  if (cfg_.use_governor) deliver(0, /*initial=*/true, time());
  refresh_pairs(0.0, false);
}

void Simulation::set_use_governor(bool on) {
  if (on && !cfg_.use_governor) {
    // Switching the governor on mid-flight: restart every reference at the agent's position.
    for (int i = 0; i < num_agents(); ++i) {
      governor::reset(*gov_model_, gov_[i], states_[i].p);
      governor::Message& m = gov_[i].last_msg;
      m.sender = i;
      m.stamp = time();
      m.v = m.p = m.p0 = m.p1 = gov_[i].v;
    }
    for (int b = 0; b < 2; ++b) {
      for (auto& box : inbox_[b]) box.clear();
      for (auto& box : inbox_key_[b]) box.clear();
      for (auto& box : held_[b]) box.clear();
    }
    cfg_.use_governor = true;
    redeliver_ = false;
    deliver(step_count_, /*initial=*/true, time());
  }
  cfg_.use_governor = on;
}

bool Simulation::set_target(int agent, const Vec3& r) {
  if (agent < 0 || agent >= num_agents() || !r.allFinite()) return false;
  targets_[agent] = r;
  return true;
}

void Simulation::run_until(double t_end) {
  while (time() < t_end - 1e-12) step();
}

void Simulation::step() {
  const int n = num_agents();
  // Measured state: the true state plus optional Gaussian noise on position and velocity.
  const bool noisy = cfg_.noise.position_std > 0.0 || cfg_.noise.velocity_std > 0.0;
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    measured_[i] = states_[i];
    if (!noisy) continue;
    for (int a = 0; a < 3; ++a) {
      const std::uint64_t base = hash_u64(cfg_.seed, kNoiseStream, static_cast<std::uint64_t>(i), step_count_);
      const double np = standard_normal(hash_u64(base, 2 * a), hash_u64(base, 2 * a + 1));
      const double nv = standard_normal(hash_u64(base, 2 * a + 6), hash_u64(base, 2 * a + 7));
      measured_[i].p[a] += cfg_.noise.position_std * np;
      measured_[i].v[a] += cfg_.noise.velocity_std * nv;
    }
  }
  if (redeliver_ && cfg_.use_governor) deliver(last_sent_step_, last_initial_, time());
  redeliver_ = false;
  phase_governor();
  if (cfg_.use_governor) exchange();
  phase_physics();
  ++step_count_;
}

void Simulation::phase_governor() {
  const int n = num_agents();
  const double t = time();
  const bool on = cfg_.use_governor;
  // The trajectory DSM costs tens of µs per agent: worth two threads even for a few agents.
  const int par_min = cfg_.governor.dsm == governor::DsmType::Trajectory ? 1 : kParallelMin;
#pragma omp parallel for schedule(static) if (n > par_min)
  for (int i = 0; i < n; ++i) {
    AgentRecord& rec = record_.agents[i];
    const auto mode = static_cast<FlightMode>(mode_[i]);
    if (mode == FlightMode::Disarmed) {
      // Motors off: the reference follows the drone (its broadcast says where it really is).
      governor::reset(*gov_model_, gov_[i], measured_[i].p);
      gov_[i].last_msg.sender = i;
      gov_[i].last_msg.stamp = t;
      rec.gov = governor::Diagnostics{};
      rec.gov.v = rec.gov.r = measured_[i].p;
      rec.gov_seconds = 0.0;
      continue;
    }
    const Vec3 r_i = mode == FlightMode::Landing ? land_point_[i] : targets_[i];
    if (!on) {
      // Direct mode: the applied reference is the target.
      gov_[i].v = r_i;
      if (mode == FlightMode::Landing) gov_[i].v.z() = measured_[i].p.z();  // straight down
      rec.gov = governor::Diagnostics{};
      rec.gov.v = rec.gov.r = gov_[i].v;
      rec.gov_seconds = 0.0;
      continue;
    }
    governor::Input in;
    in.id = i;
    in.t = t;
    in.Ts = dt_control_;
    in.x = &measured_[i];
    in.r = r_i;
    in.inbox_refs = inbox_[box_][i];
    const std::uint64_t t0 = ticks_now();
    // Diagnostics go straight into this step's record (no per-agent copy later).
    governor::update(*gov_model_, gov_[i], in, &rec.gov);
    rec.gov_seconds = ticks_to_seconds(t0, ticks_now());
  }
}

void Simulation::exchange() {
  const std::size_t slots = sent_.size();
  const std::size_t k = static_cast<std::size_t>(step_count_);
  // Broadcast this step's messages into the ring.
  std::vector<governor::Message>& now = sent_[k % slots];
  std::vector<InboxKey>& now_key = sent_key_[k % slots];
  const int n = num_agents();
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    now[i] = gov_[i].last_msg;
    now_key[i] = InboxKey{now[i].sender, now[i].stamp};
  }
  // Deliver the messages sent delay steps ago (visible to the governors from the next step).
  const std::size_t d = static_cast<std::size_t>(delay_steps_);
  if (k >= d) deliver(k - d, false, static_cast<double>(step_count_ + 1) * dt_control_);
}

const std::vector<governor::Message>& Simulation::inbox(int agent) const {
  const auto i = static_cast<std::size_t>(agent);
  if (inbox_copy_at_[i] != deliveries_) {
    std::vector<governor::Message>& c = inbox_copy_[i];
    c.clear();
    for (const governor::Message* m : inbox_[box_][i]) c.push_back(*m);
    inbox_copy_at_[i] = deliveries_;
  }
  return inbox_copy_[i];
}

void Simulation::deliver(std::uint64_t sent_step, bool initial, double t_read) {
  const int n = num_agents();
  const governor::Message* msgs = initial ? nullptr : sent_[sent_step % sent_.size()].data();
  const InboxKey* keys = initial ? nullptr : sent_key_[sent_step % sent_.size()].data();
  last_sent_step_ = sent_step;
  last_initial_ = initial;
  // Sender and stamp of j's message being delivered, from the compact key array.
  auto key_of = [&](int j) {
    return initial ? InboxKey{gov_[j].last_msg.sender, gov_[j].last_msg.stamp} : keys[j];
  };
  const double expire = std::max(1.0, 10.0 * cfg_.channel.timeout);
  const double t_now = time();
  const double loss = cfg_.channel.loss;
  const double range2 = cfg_.channel.range * cfg_.channel.range;
  const bool lossy = loss > 0.0 || cfg_.channel.range < 1e8;  // a neighbour may be heard late
  const bool brute = cfg_.brute_force_neighbours;
  governor::SphereReach reach = governor::sphere_reach(*gov_model_, dt_control_, lossy);
  reach.exact = reach.exact && !cfg_.deliver_all_in_radius;
  double radius = 0.0, r_base = 0.0, r_slope = 0.0;
  if (reach.exact) {
    // Spheres: j's message can act in i's next update iff ‖W(v_j,sent − v_i)‖ ≤ reach(age), with
    // v_i the reference i has now (its next update starts from it). Candidates come from a list
    // over the current references W·v; a sender's delivered reference is at most shift_max from
    // its current one.
    double shift_max = 0.0, age_max = 0.0;
    ref_pts_.resize(n);
    sent_w_.resize(n);
#pragma omp parallel for schedule(static) reduction(max : shift_max, age_max) if (n > kParallelMin)
    for (int j = 0; j < n; ++j) {
      ref_pts_[j] = reach.metric.cwiseProduct(gov_[j].v);
      sent_w_[j] = reach.metric.cwiseProduct(initial ? gov_[j].last_msg.v : msgs[j].v);
      shift_max = std::max(shift_max, (sent_w_[j] - ref_pts_[j]).norm());
      const InboxKey kj = key_of(j);
      if (kj.sender >= 0) age_max = std::max(age_max, t_read - kj.stamp);
      positions_[j] = states_[j].p;
    }
    radius = reach.reach(age_max) + shift_max;
    if (!brute) ref_list_.ensure(ref_pts_, radius, grid_);
  } else {
    // Tubes: each agent's object extent (its own newest and the one being delivered), plus how
    // far it may have moved since it broadcast (delay + a step). A pair is delivered when within
    // the governor's interaction radius for the mean of the two extents; the list uses the
    // largest.
    const double age = cfg_.channel.delay + 2.0 * dt_control_;
    double ext_max = 0.0;
    extent_.resize(n);
    // Without delay the message delivered is the newest one (one extent to compute).
    const bool same = initial || delay_steps_ == 0;
#pragma omp parallel for schedule(static) reduction(max : ext_max) if (n > kParallelMin)
    for (int j = 0; j < n; ++j) {
      double e = governor::message_extent(gov_[j].last_msg);
      if (!same) e = std::max(e, governor::message_extent(msgs[j]));
      extent_[j] = e + states_[j].v.norm() * age;
      ext_max = std::max(ext_max, extent_[j]);
      positions_[j] = states_[j].p;
    }
    radius = std::min(cfg_.channel.range, governor::interaction_radius(*gov_model_, ext_max, age));
    r_base = governor::interaction_radius(*gov_model_, 0.0, age);
    r_slope = (radius - r_base) / std::max(ext_max, 1e-12);  // radius grows linearly in the extent
    if (!brute) pos_list_.ensure(positions_, radius, grid_);
  }
  const int nb = box_ ^ 1;  // the buffer this delivery writes
  // A complete channel (no loss, unlimited range; an agent whose position is not finite counts as
  // in range): the merge below keeps nothing from the old inbox.
  const bool complete = !initial && !lossy;
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    // This step's deliveries, sorted by sender, merged with the inbox (also sorted by sender):
    // the newest message of each neighbour is kept (a queue of one), O(k) for k neighbours.
    thread_local std::vector<int> heard;
    thread_local std::vector<std::size_t> kept;  // entries of out to copy into held_
    heard.clear();
    std::vector<const governor::Message*>& out = inbox_[nb][i];
    std::vector<InboxKey>& out_key = inbox_key_[nb][i];
    out.clear();
    out_key.clear();
    // A complete channel fills the new inbox at once (see below); otherwise `heard` is merged.
    auto hear = [&](int j) {
      if (complete) {
        out.push_back(&msgs[j]);
        out_key.push_back(keys[j]);
      } else {
        heard.push_back(j);
      }
    };
    // Sender j's message of sent_step is lost on its way to receiver rcv (counter-based draw).
    auto lost = [&](int j, int rcv) {
      return loss > 0.0 &&
             u01(hash_u64(cfg_.seed, kLossStream, static_cast<std::uint64_t>(j) * 0x100000001ull + rcv, sent_step)) < loss;
    };
    // ... or reaches it: within range and not lost.
    auto not_lost = [&](int j, int rcv) {
      return (positions_[j] - positions_[rcv]).squaredNorm() <= range2 && !lost(j, rcv);
    };
    if (reach.exact) {
      for_each_neighbour(brute, ref_list_.start, ref_list_.idx, ref_pts_, i, radius, [&](int j) {
        const InboxKey kj = key_of(j);
        if (kj.sender < 0 || !reach.can_act(ref_pts_[i], sent_w_[j], t_read - kj.stamp)) return;
        if ((positions_[j] - positions_[i]).squaredNorm() > range2) return;
        if (!initial && lost(j, i)) return;
        hear(j);
      });
    } else {
      for_each_neighbour(brute, pos_list_.start, pos_list_.idx, positions_, i, radius, [&](int j) {
        // Distance first (positions and extents are compact; the message is read only if near).
        const double pair_r = std::min(cfg_.channel.range, r_base + r_slope * 0.5 * (extent_[i] + extent_[j]));
        if ((positions_[j] - positions_[i]).squaredNorm() > pair_r * pair_r) return;
        if (key_of(j).sender < 0) return;
        if (!initial && lost(j, i)) return;
        hear(j);
      });
    }
    // heard is sorted by sender (the neighbour loop visits increasing indices).
    // Merge into the other buffer: fresh messages by pointer into the ring slot being delivered;
    // kept ones (not heard this step, or newer than the delivery) copied into this receiver's
    // held_ buffer, whose old copies and the ring slot delivered last step are still intact.
    const std::vector<const governor::Message*>& box = inbox_[box_][i];
    const std::vector<InboxKey>& box_key = inbox_key_[box_][i];
    kept.clear();
    if (complete) {
      // Nothing lost and everyone in range: every old message is either replaced by a newer one
      // or dropped (see below), so the inbox is exactly what was heard; no merge, no copies.
      held_[nb][i].clear();
      continue;
    }
    std::size_t a = 0, h = 0;
    while (a < box.size() || h < heard.size()) {
      const int sa = a < box.size() ? box_key[a].sender : INT32_MAX;
      const int sh = h < heard.size() ? heard[h] : INT32_MAX;
      if (sh < sa) {
        if (initial) kept.push_back(out.size());
        out.push_back(initial ? &gov_[sh].last_msg : &msgs[sh]);
        out_key.push_back({sh, key_of(sh).stamp});
        ++h;
      } else if (sa < sh) {
        // Not heard this step. If only the interaction radius kept it out (in range and not lost),
        // a complete channel would have delivered a fresh message that cannot interact: drop the
        // old one, which would otherwise age into a "stale neighbour" that freezes v (§6.3) for a
        // sender that is far away. Otherwise keep it unless it is too old to matter.
        if (!initial && not_lost(sa, i)) {
          ++a;
          continue;
        }
        if (t_now - box_key[a].stamp <= expire) {
          kept.push_back(out.size());
          out.push_back(box[a]);
          out_key.push_back(box_key[a]);
        }
        ++a;
      } else {
        const governor::Message* m = initial ? &gov_[sh].last_msg : &msgs[sh];
        const double stamp = key_of(sh).stamp;
        const bool newer = stamp >= box_key[a].stamp;
        if (initial || !newer) kept.push_back(out.size());
        out.push_back(newer ? m : box[a]);
        out_key.push_back(newer ? InboxKey{sh, stamp} : box_key[a]);
        ++a;
        ++h;
      }
    }
    std::vector<governor::Message>& copies = held_[nb][i];
    copies.resize(kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k) {
      copies[k] = *out[kept[k]];
      out[kept[k]] = &copies[k];
    }
  }
  box_ = nb;
  ++deliveries_;
}

void Simulation::phase_physics() {
  const int n = num_agents();
  const double floor_z = cfg_.world.room.min.z();
  // Controller at the control rate, from the measured state; no motor command when Disarmed.
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    // This step's per-agent distances start afresh (filled by the substeps' checks).
    AgentRecord& rec = record_.agents[i];
    rec.nearest = 1e9;
    rec.nearest_id = -1;
    rec.wall_clearance = 1e9;
    rec.violation = false;
    const auto mode = static_cast<FlightMode>(mode_[i]);
    if (mode == FlightMode::Disarmed) {
      ctrl_[i] = control::ControlOutput{};
      ref_[i] = gov_[i].v;
      continue;
    }
    Vec3 ref = gov_[i].v;
    if (mode == FlightMode::Landing) {
      // Last part of a landing: once the governor has brought the reference into the floor's
      // influence margin (R + ζ_w; in direct mode at once) and the drone is near it and slow, the
      // controller's reference goes on straight down to below the floor at kTouchdownSpeed, as
      // long as no neighbour's broadcast object is in the column under it.
      double& zt = touchdown_z_[i];
      const double zone = floor_z + cfg_.agent_radius + cfg_.governor.zeta_w;
      const bool near = std::abs(measured_[i].p.z() - ref.z()) < 0.05 && measured_[i].v.norm() < 0.2;
      if (std::isnan(zt) && (!cfg_.use_governor || (ref.z() <= zone && near)))
        zt = std::min(ref.z(), measured_[i].p.z());
      if (!std::isnan(zt)) {
        const bool clear = landing_column_clear(ref, zt + cfg_.agent_radius, cfg_.agent_radius, i, inbox_[box_][i]);
        if (clear) zt = std::max(zt - kTouchdownSpeed * dt_control_, floor_z - 0.05);
        ref.z() = zt;
      }
    }
    ctrl_[i] = control::lee_control(cfg_.agents[i].params, cfg_.gains, measured_[i], ref);
    ref_[i] = ref;
  }
  record_.violations.clear();
  record_.min_separation = 1e9;
  record_.min_clearance = 1e9;
  for (int s = 0; s < substeps_; ++s) {
#pragma omp parallel for schedule(static) if (n > kParallelMin)
    for (int i = 0; i < n; ++i)
      model::rk4_step(cfg_.agents[i].params, ctrl_[i].f_cmd, dt_physics_, floor_z, states_[i]);
    detect_violations(time() + (s + 1) * dt_physics_, s + 1 == substeps_);
  }
  // Touch-down ends a landing: motors off.
  for (int i = 0; i < n; ++i)
    if (mode_[i] == static_cast<std::uint8_t>(FlightMode::Landing) && states_[i].landed) {
      mode_[i] = static_cast<std::uint8_t>(FlightMode::Disarmed);
      touchdown_z_[i] = std::nan("");
    }
  // Fill the step record (each agent writes its own entry).
  record_.t = time() + dt_control_;
  record_.step = step_count_;
  double min_sep = 1e9, min_clear = 1e9;
#pragma omp parallel for schedule(static) reduction(min : min_sep, min_clear) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    AgentRecord& rec = record_.agents[i];
    const model::QuadState& x = states_[i];
    rec.p = x.p;
    rec.vel = x.v;
    rec.q = x.q;
    rec.w = x.w;
    rec.v = ref_[i];  // = the governor's v, except in the last part of a landing
    rec.r = targets_[i];
    rec.f = x.f;
    rec.f_cmd = ctrl_[i].f_cmd;
    rec.thrust_cmd = ctrl_[i].thrust;
    rec.saturated = ctrl_[i].saturated;
    rec.landed = x.landed;
    rec.motors_off = mode_[i] == static_cast<std::uint8_t>(FlightMode::Disarmed);
    update_stall(i, rec);
    min_sep = std::min(min_sep, rec.nearest);
    min_clear = std::min(min_clear, rec.wall_clearance);
  }
  violations_total_ += record_.violations.size();
  record_.min_separation = min_sep;
  record_.min_clearance = min_clear;
}

void Simulation::update_stall(int i, AgentRecord& rec) {
  const StallConfig& c = cfg_.stall;
  const double t = record_.t;
  const bool governed = cfg_.use_governor && mode_[i] == static_cast<std::uint8_t>(FlightMode::Flying);
  const Vec3& r = rec.gov.r_clamped;
  const double d = (gov_[i].v - r).norm();
  // Progress (or a new target, or none to reach) restarts the clock.
  if (!governed || !(d > c.away) || r != stall_target_[i] || d < stall_best_[i] - c.progress) {
    stall_target_[i] = r;
    stall_best_[i] = d;
    stall_since_[i] = t;
  }
  rec.stalled_for = t - stall_since_[i];
  rec.stalled = rec.stalled_for > c.time;
}

void Simulation::detect_violations(double t, bool final_substep) {
  const int n = num_agents();
  const double R = cfg_.agent_radius;
  const double floor_z = cfg_.world.room.min.z();
  // Body clearance to the room and obstacles. The floor does not count while an agent is
  // landed or still taking off (its body has not yet cleared the floor once), nor while it goes
  // down to it on purpose (last part of a landing, or motors off).
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    const model::QuadState& x = states_[i];
    if (x.landed || mode_[i] == static_cast<std::uint8_t>(FlightMode::Disarmed) || !std::isnan(touchdown_z_[i]))
      floor_cleared_[i] = 0;
    else if (floor_cleared_[i] == 0 && x.p.z() - floor_z >= R) floor_cleared_[i] = 1;
    else if (floor_cleared_[i] == 1 && x.v.z() <= 0.0) floor_cleared_[i] = 2;
    // Violations count the floor from the moment the body has cleared it; the clearance metric
    // from the end of the take-off climb (vertical speed ≤ 0 once cleared), since the clearance
    // at the instant of clearing is 0 by construction and every take-off would read as a near miss.
    const double c = cfg_.world.clearance(x.p, R, floor_cleared_[i] != 0);
    AgentRecord& rec = record_.agents[i];
    rec.wall_clearance =
        std::min(rec.wall_clearance, floor_cleared_[i] == 1 ? cfg_.world.clearance(x.p, R, false) : c);
    pair_flag_[i] = c < 0.0;
  }
  for (int i = 0; i < n; ++i)
    if (pair_flag_[i]) {
      record_.agents[i].violation = true;
      record_.violations.push_back(Violation{t, i, -1, record_.agents[i].wall_clearance});
    }
  // Pairs closer than 2R. Between step ends only the candidate pairs can collide (those found
  // within 2R + the largest closing distance of one step); at the step's end a full grid search.
  if (!final_substep) {
    for (const auto& [i, j] : candidates_) {
      const double d = (states_[j].p - states_[i].p).norm();
      if (d < 2.0 * R) {
        record_.agents[i].violation = record_.agents[j].violation = true;
        record_.violations.push_back(Violation{t, i, j, d});
      }
      for (const auto& [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
        AgentRecord& rec = record_.agents[a];
        if (d < rec.nearest) {
          rec.nearest = d;
          rec.nearest_id = b;
        }
      }
    }
    return;
  }
  refresh_pairs(t, true);
}

void Simulation::refresh_pairs(double t, bool record_violations) {
  const int n = num_agents();
  const double R = cfg_.agent_radius;
  // Largest distance two agents can close in one control step: each moves at most
  // ‖v‖ dt + ½ a_max dt² with a_max = 4 f_max / m + g.
  double v_max = 0.0;
#pragma omp parallel for schedule(static) reduction(max : v_max) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    v_max = std::max(v_max, states_[i].v.norm());
    positions_[i] = states_[i].p;
  }
  const double a_max = a_max_;
  const double dt = dt_control_;
  const double reach = 2.0 * R + 2.0 * (v_max * dt + 0.5 * a_max * dt * dt) + 1e-9;
  const double radius = std::max(kNearestRadius, reach);
  if (!cfg_.brute_force_neighbours) pos_list_.ensure(positions_, radius, grid_);
  // Each agent writes only its own entry; the rare close pairs are gathered afterwards.
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    AgentRecord& rec = record_.agents[i];
    bool close = false;
    for_each_neighbour(cfg_.brute_force_neighbours, pos_list_.start, pos_list_.idx, positions_, i, radius, [&](int j) {
      const double d = (positions_[j] - positions_[i]).norm();
      if (d < rec.nearest || (d == rec.nearest && j < rec.nearest_id)) {
        rec.nearest = d;
        rec.nearest_id = j;
      }
      close |= (j > i && d < reach);
    });
    pair_flag_[i] = close;
  }
  candidates_.clear();
  for (int i = 0; i < n; ++i) {
    if (!pair_flag_[i]) continue;
    for_each_neighbour(cfg_.brute_force_neighbours, pos_list_.start, pos_list_.idx, positions_, i, reach, [&](int j) {
      if (j <= i) return;
      candidates_.emplace_back(i, j);
      const double d = (positions_[j] - positions_[i]).norm();
      if (record_violations && d < 2.0 * R) {
        record_.agents[i].violation = record_.agents[j].violation = true;
        record_.violations.push_back(Violation{t, i, j, d});
      }
    });
  }
}

void Simulation::NeighbourList::ensure(const std::vector<Vec3>& pts, double r, world::NeighbourGrid& grid) {
  const int n = static_cast<int>(pts.size());
  // Valid while r + 2·(largest displacement since the build) ≤ radius: a pair within r now was
  // within radius at the build. Non-finite points force a rebuild.
  bool valid = radius >= 0.0 && static_cast<int>(at.size()) == n;
  double d2_max = 0.0;
  int bad = 0;
  if (valid) {
#pragma omp parallel for schedule(static) reduction(max : d2_max) reduction(+ : bad) if (n > kParallelMin)
    for (int i = 0; i < n; ++i) {
      const double d2 = (pts[i] - at[i]).squaredNorm();
      bad += !(d2 <= 1e300);
      d2_max = std::max(d2_max, d2);
    }
  }
  valid = valid && bad == 0;
  if (valid && r + 2.0 * std::sqrt(d2_max) + 1e-9 <= radius) return;
  // Rebuild through the grid: each point's neighbours within radius, sorted by index.
  ++builds;
  radius = r + list_skin(r);
  at = pts;
  grid.build(pts, 2.0 * radius);  // queries of radius ≤ cell/2 visit 8 cells
  start.assign(n + 1, 0);
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    int c = 0;
    grid.for_each_within(i, radius, [&](int) { ++c; });
    start[i + 1] = c;
  }
  for (int i = 0; i < n; ++i) start[i + 1] += start[i];
  idx.resize(static_cast<std::size_t>(start[n]));
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    int k = start[i];
    grid.for_each_within(i, radius, [&](int j) { idx[k++] = j; });
    std::sort(idx.begin() + start[i], idx.begin() + start[i + 1]);
  }
}

}  // namespace derg::sim
