// The swarm simulation's fixed-step loop (docs/architecture.md "One step, as data").
#include "core/sim/simulation.h"

#include "core/common/rng.h"
#include "core/common/tick_clock.h"
#include "core/sim/model_gap.h"
#include "core/sim/neighbour_list.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace derg::sim {

namespace {

// Stream identifiers for the counter-based random numbers.
constexpr std::uint64_t kNoiseStream = 0x6E6F697365ull;  // "noise"

// Neighbour radius used for the nearest-agent metric in step records, m.
constexpr double kNearestRadius = 0.5;

Quat yaw_quat(double yaw) { return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())); }

}  // namespace

namespace {
// The governor model of cfg, after cfg itself is checked (the channel is built from cfg before
// the constructor's body runs, so nothing is built from an invalid one); null with err if not.
governor::ModelPtr checked_model(const SimConfig& cfg, Error& err) {
  err = cfg.validate();
  if (err) return nullptr;
  governor::ModelPtr m = governor::make_model(cfg.governor, cfg.world, cfg.agents.front().params, cfg.gains,
                                              cfg.agent_radius, err, 1.0 / cfg.control_rate);
  if (!m) err.message = "governor: " + err.message;
  return m;
}

// The public constructor's precondition (docs/errors.md, rule 3): an invalid configuration
// there is a programming error, not an input error.
governor::ModelPtr model_or_abort(const SimConfig& cfg) {
  Error err;
  governor::ModelPtr m = checked_model(cfg, err);
  if (!m) {
    std::fprintf(stderr, "sim::Simulation: invalid configuration (use Simulation::create): %s\n", err.str().c_str());
    std::abort();
  }
  return m;
}
}  // namespace

std::unique_ptr<Simulation> Simulation::create(SimConfig cfg, Error& err) {
  governor::ModelPtr m = checked_model(cfg, err);
  if (!m) return nullptr;
  return std::unique_ptr<Simulation>(new Simulation(std::move(cfg), std::move(m)));
}

Simulation::Simulation(SimConfig cfg) : Simulation(cfg, model_or_abort(cfg)) {}

Simulation::Simulation(SimConfig cfg, governor::ModelPtr model)
    : cfg_(std::move(cfg)),
      channel_(cfg_.channel, 1.0 / cfg_.control_rate, cfg_.seed,
               RadioOptions{cfg_.brute_force_neighbours, cfg_.deliver_all_in_radius}) {
  dt_control_ = 1.0 / cfg_.control_rate;
  substeps_ = static_cast<int>(std::lround(cfg_.physics_rate / cfg_.control_rate));
  dt_physics_ = dt_control_ / substeps_;
  gov_model_ = std::move(model);
  reset();
}

Simulation::~Simulation() = default;

bool Simulation::accepts_governor_config(const governor::GovernorConfig& g) const {
  Error err;
  return governor::make_model(g, cfg_.world, cfg_.agents.front().params, cfg_.gains, cfg_.agent_radius, err,
                              dt_control_) != nullptr;
}

Error Simulation::set_governor_config(const governor::GovernorConfig& g) {
  Error err;
  governor::ModelPtr m =
      governor::make_model(g, cfg_.world, cfg_.agents.front().params, cfg_.gains, cfg_.agent_radius, err, dt_control_);
  if (!m) return err;
  gov_model_ = std::shared_ptr<const governor::Model>(std::move(m));
  cfg_.governor = g;
  redeliver_ = true;  // which messages can act depends on the configuration
  return {};
}

bool Simulation::emergency_stop(int agent) {
  if (agent < 0 || agent >= num_agents()) return false;
  modes_.stop(static_cast<std::size_t>(agent));
  return true;
}

bool Simulation::land(int agent) {
  if (agent < 0 || agent >= num_agents()) return false;
  const auto i = static_cast<std::size_t>(agent);
  const Vec3 v = gov_[i].started ? gov_[i].v : states_[i].p;
  if (modes_.start_landing(i, v, cfg_.world.room.min.z())) targets_[i] = modes_.land_point(i);
  return true;
}

bool Simulation::arm(int agent) {
  if (agent < 0 || agent >= num_agents()) return false;
  const auto i = static_cast<std::size_t>(agent);
  if (!modes_.arm(i)) return true;
  targets_[i] = states_[i].p;
  governor::reset(*gov_model_, gov_[i], states_[i].p);
  gov_[i].last_msg.sender = agent;
  gov_[i].last_msg.stamp = time();
  hand_vel_[i].setZero();
  silence_hand_flown();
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
  modes_.reset(n);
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
      s.f = a.params.hover_motors();
    }
    targets_[i] = s.p;
    governor::reset(*gov_model_, gov_[i], s.p);
  }
  measured_ = states_;
  channel_.reset(static_cast<int>(n));
  inbox_copy_.assign(n, {});
  inbox_copy_at_.assign(n, 0);
  positions_.resize(n);
  pos_list_.radius = -1.0;  // agents moved: the lists are rebuilt at their first use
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
  // Movers (docs/theory.md §15): people at the start of their paths, hand-flown drones silent.
  hand_vel_.assign(n, Vec3::Zero());
  hand_on_.resize(n);
  for (std::size_t i = 0; i < n; ++i) hand_on_[i] = cfg_.agents[i].hand_flown.on ? 1 : 0;
  rebuild_hand_index();
  const std::size_t nm = cfg_.movers.size();
  mover_p0_.resize(nm);
  mover_p1_.resize(nm);
  mover_goal_.assign(nm, Vec3::Constant(std::nan("")));
  for (std::size_t k = 0; k < nm; ++k) mover_p0_[k] = mover_p1_[k] = mover_path_position(cfg_.movers[k], 0.0);
  mover_obs_.clear();
  mover_exceeded_total_ = 0;
  mover_cornered_total_ = 0;
  silence_hand_flown();
  redeliver_ = false;
  if (cfg_.use_governor) channel_.seed(channel_input(), 0);
  refresh_pairs(0.0, false);
  if (nm > 0 || !hand_idx_.empty()) mover_record();
}

void Simulation::rebuild_hand_index() {
  hand_idx_.clear();
  for (std::size_t i = 0; i < hand_on_.size(); ++i)
    if (hand_on_[i]) hand_idx_.push_back(static_cast<int>(i));
}

Error Simulation::set_hand_flown(int agent, bool on) {
  if (agent < 0 || agent >= num_agents()) return Error{"hand: no agent " + std::to_string(agent)};
  const auto i = static_cast<std::size_t>(agent);
  if ((hand_on_[i] != 0) == on) return {};
  const std::string who = "hand: agent " + std::to_string(agent) + " (" + cfg_.agents[i].name + ")";
  if (modes_.mode(i) != FlightMode::Flying) return Error{who + " is not flying; take it off first"};
  const HandFlown& h = cfg_.agents[i].hand_flown;
  if (on && states_[i].v.norm() > h.max_speed) {
    std::ostringstream os;
    os << who << " flies at " << states_[i].v.norm() << " m/s, faster than its hand_flown.max_speed " << h.max_speed
       << " m/s: its neighbours could not bound where it goes (wait until it is slower)";
    return Error{os.str()};
  }
  hand_on_[i] = on ? 1 : 0;
  rebuild_hand_index();
  hand_vel_[i].setZero();
  // Taken by hand it holds where its reference is until the pilot moves its target.
  if (on) targets_[i] = gov_[i].v;
  if (!on) {
    // Back under the governor (§15 "At run time"): it restarts at its position, as after arm().
    governor::reset(*gov_model_, gov_[i], states_[i].p);
    governor::Message& m = gov_[i].last_msg;
    m.sender = agent;
    m.stamp = time();
    m.v = m.p = m.p0 = m.p1 = gov_[i].v;
  }
  silence_hand_flown();
  if (cfg_.use_governor) {
    // The change is announced: every inbox is filled again from the current messages (a
    // hand-flown drone sends none, so its neighbours keep out of it as a mover only).
    channel_.clear_inboxes();
    channel_.seed(channel_input(), step_count_);
    redeliver_ = false;
  }
  if (cfg_.movers.empty() && hand_idx_.empty()) {
    // No mover left: the last step's mover records describe nothing any more.
    record_.movers.clear();
    record_.movers_exceeding = 0;
    record_.movers_cornered = 0;
    record_.min_mover_clearance = StepRecord{}.min_mover_clearance;
  }
  return {};
}

void Simulation::silence_hand_flown() {
  // A hand-flown drone sends no message: its neighbours see it only as a mover (§15).
  for (int i : hand_idx_) {
    gov_[i].last_msg.sender = -1;
    gov_[i].last_msg.stamp = -1.0;
  }
}

bool Simulation::set_mover_goal(int mover, double x, double y) {
  if (mover < 0 || mover >= num_movers() || !std::isfinite(x) || !std::isfinite(y)) return false;
  mover_goal_[mover] = Vec3(x, y, 0.0);
  return true;
}

void Simulation::advance_movers() {
  const double t = time(), dt = dt_control_;
  const double floor_z = cfg_.world.room.min.z();
  const double T = cfg_.mover_horizon + dt;  // the reaction time, and this step's own motion
  mover_obs_.clear();
  for (std::size_t k = 0; k < cfg_.movers.size(); ++k) {
    const MoverSetup& ms = cfg_.movers[k];
    mover_p0_[k] = mover_p1_[k];
    const Vec3& g = mover_goal_[k];
    if (std::isnan(g.x())) {
      mover_p1_[k] = mover_path_position(ms, t + dt);
    } else {
      const Vec3 d = g - mover_p0_[k];
      const double dist = d.norm(), step = ms.max_speed * dt;
      mover_p1_[k] = dist <= step ? g : Vec3(mover_p0_[k] + d * (step / dist));
    }
    governor::Mover o;
    o.x = mover_p0_[k].x();
    o.y = mover_p0_[k].y();
    o.z0 = floor_z;
    o.z1 = floor_z + ms.height - ms.radius;
    o.radius = ms.radius;
    o.reach = ms.max_speed * T;
    mover_obs_.push_back(o);
  }
  for (int i : hand_idx_) {
    const Vec3& p = measured_[i].p;
    governor::Mover o;
    o.x = p.x();
    o.y = p.y();
    o.z0 = o.z1 = p.z();
    o.radius = cfg_.agent_radius + cfg_.governor.error_position;
    o.reach = cfg_.agents[i].hand_flown.max_speed * T;
    o.agent = i;
    mover_obs_.push_back(o);
  }
}

void Simulation::hand_flown_reference(int i, const Vec3& r) {
  // The reference goes to the target with speed and acceleration limited to kHandShaping × the
  // stated bounds, braking so as to stop at it; without `enforce` it jumps there.
  const HandFlown& h = cfg_.agents[i].hand_flown;
  Vec3& v = gov_[i].v;
  Vec3& u = hand_vel_[i];
  if (!h.enforce) {
    v = r;
    u.setZero();
    return;
  }
  const double dt = dt_control_, vmax = kHandShaping * h.max_speed, amax = kHandShaping * h.max_accel;
  const Vec3 d = r - v;
  const double dist = d.norm();
  Vec3 want = Vec3::Zero();
  if (dist > 1e-9) want = d * (std::min({vmax, std::sqrt(2.0 * amax * dist), dist / dt}) / dist);
  Vec3 dv = want - u;
  const double dvn = dv.norm();
  if (dvn > amax * dt) dv *= amax * dt / dvn;
  u += dv;
  v += u * dt;
}

void Simulation::mover_violations(double t, double frac) {
  // People's bodies against every drone's at each physics substep (capsule against sphere);
  // hand-flown drones are checked as agents (pairs).
  const double R = cfg_.agent_radius, floor_z = cfg_.world.room.min.z();
  for (std::size_t k = 0; k < cfg_.movers.size(); ++k) {
    const MoverSetup& ms = cfg_.movers[k];
    const Vec3 c = mover_p0_[k] + frac * (mover_p1_[k] - mover_p0_[k]);
    for (int i = 0; i < num_agents(); ++i) {
      const Vec3& p = states_[i].p;
      const Vec3 q(c.x(), c.y(), std::clamp(p.z(), floor_z, floor_z + ms.height - ms.radius));
      const double cl = (p - q).norm() - ms.radius - R;
      if (cl < 0.0) {
        record_.agents[i].violation = true;
        record_.violations.push_back(Violation{t, i, -1, cl});
      }
    }
  }
}

void Simulation::mover_record() {
  // What each mover did this step, whether it kept its bound, and how close the governed drones
  // came to it (body to body, at the step's end).
  const double R = cfg_.agent_radius, floor_z = cfg_.world.room.min.z(), dt = dt_control_;
  const double T = cfg_.mover_horizon + dt;
  record_.movers.resize(cfg_.movers.size() + hand_idx_.size());
  record_.movers_exceeding = 0;
  record_.min_mover_clearance = 1e9;
  std::size_t k = 0;
  for (; k < cfg_.movers.size(); ++k) {
    const MoverSetup& ms = cfg_.movers[k];
    MoverRecord& mr = record_.movers[k];
    mr.p = Vec3(mover_p1_[k].x(), mover_p1_[k].y(), floor_z);
    mr.vel = (mover_p1_[k] - mover_p0_[k]) / dt;
    mr.radius = ms.radius;
    mr.height = ms.height;
    mr.max_speed = ms.max_speed;
    mr.reach = ms.max_speed * T;
    mr.agent = -1;
    mr.exceeded = mr.vel.norm() > ms.max_speed * (1.0 + 1e-9);
  }
  for (int i : hand_idx_) {
    MoverRecord& mr = record_.movers[k++];
    const HandFlown& h = cfg_.agents[i].hand_flown;
    mr.p = states_[i].p;
    mr.vel = states_[i].v;
    mr.radius = R;
    mr.height = 0.0;
    mr.max_speed = h.max_speed;
    mr.reach = h.max_speed * T;
    mr.agent = i;
    mr.exceeded = mr.vel.norm() > h.max_speed;
  }
  for (const MoverRecord& mr : record_.movers) record_.movers_exceeding += mr.exceeded;
  mover_exceeded_total_ += static_cast<std::uint64_t>(record_.movers_exceeding);
  double best = 1e9;
  for (int i = 0; i < num_agents(); ++i) {
    if (hand_on_[i]) continue;
    const Vec3& p = states_[i].p;
    for (const MoverRecord& mr : record_.movers) {
      if (mr.agent == i) continue;
      const double top = mr.agent < 0 ? mr.p.z() + mr.height - mr.radius : mr.p.z();
      const Vec3 q(mr.p.x(), mr.p.y(), std::clamp(p.z(), mr.p.z(), top));
      best = std::min(best, (p - q).norm() - mr.radius - R);
    }
  }
  record_.min_mover_clearance = best;
  // Cornered (§15 case 2): the reachable set the governors were given this step covers a governed
  // agent's reference (slack of v ≤ 0, so its mover term froze v): it had nowhere to retreat.
  record_.movers_cornered = 0;
  if (!cfg_.use_governor) return;
  for (int i = 0; i < num_agents(); ++i) {
    if (hand_on_[i] || modes_.mode(static_cast<std::size_t>(i)) != FlightMode::Flying) continue;
    const Vec3& v = gov_[i].v;
    for (const governor::Mover& o : mover_obs_) {
      if (o.agent == i) continue;
      const Vec3 q(o.x, o.y, std::clamp(v.z(), o.z0, o.z1));
      if ((v - q).norm() - o.radius - o.reach - cfg_.agent_radius <= 0.0) {
        ++record_.movers_cornered;
        break;
      }
    }
  }
  mover_cornered_total_ += static_cast<std::uint64_t>(record_.movers_cornered);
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
    channel_.clear_inboxes();
    cfg_.use_governor = true;
    redeliver_ = false;
    silence_hand_flown();
    channel_.seed(channel_input(), step_count_);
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

Vec3 Simulation::error_direction(int i) const {
  const NoiseConfig& nz = cfg_.noise;
  if (nz.mode == NoiseMode::Bias) {
    // A slowly turning horizontal direction, tilted 30° up, its phase set by the agent index.
    const double th = 2.0 * M_PI * (time() / nz.bias_period + 0.618034 * i);
    return Vec3(std::cos(th) * 0.8660254, std::sin(th) * 0.8660254, 0.5);
  }
  // Adversarial: away from the nearest hazard, measured from the body's surface.
  const Vec3& p = states_[i].p;
  const double R = cfg_.agent_radius;
  double best = 1e300;
  Vec3 u = Vec3::UnitZ();
  for (const world::Plane& pl : cfg_.world.room.planes()) {
    const double slack = pl.n.dot(p) + pl.d - R;  // n points into the room
    if (slack < best) {
      best = slack;
      u = pl.n;
    }
  }
  for (const world::Cylinder& c : cfg_.world.cylinders) {
    Vec3 d(p.x() - c.x, p.y() - c.y, 0.0);
    const double dist = d.norm();
    if (dist - c.radius - R < best && dist > 1e-9) {
      best = dist - c.radius - R;
      u = d / dist;
    }
  }
  for (int j = 0; j < num_agents(); ++j) {
    if (j == i) continue;
    const Vec3 d = p - states_[j].p;
    const double dist = d.norm();
    if (dist - 2.0 * R < best && dist > 1e-9) {
      best = dist - 2.0 * R;
      u = d / dist;
    }
  }
  return u;
}

void Simulation::step() {
  const int n = num_agents();
  // Measured state: the true state plus the measurement error (NoiseConfig).
  const NoiseConfig& nz = cfg_.noise;
  const bool gaussian = nz.mode == NoiseMode::Gaussian;
  const bool noisy =
      gaussian ? nz.position_std > 0.0 || nz.velocity_std > 0.0 : nz.position_bound > 0.0 || nz.velocity_bound > 0.0;
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    measured_[i] = states_[i];
    if (!noisy) continue;
    if (!gaussian) {
      const Vec3 u = error_direction(i);
      measured_[i].p += nz.position_bound * u;
      measured_[i].v += nz.velocity_bound * u;
      continue;
    }
    for (int a = 0; a < 3; ++a) {
      const std::uint64_t base = hash_u64(cfg_.seed, kNoiseStream, static_cast<std::uint64_t>(i), step_count_);
      const double np = standard_normal(hash_u64(base, 2 * a), hash_u64(base, 2 * a + 1));
      const double nv = standard_normal(hash_u64(base, 2 * a + 6), hash_u64(base, 2 * a + 7));
      measured_[i].p[a] += cfg_.noise.position_std * np;
      measured_[i].v[a] += cfg_.noise.velocity_std * nv;
    }
  }
  if (redeliver_ && cfg_.use_governor) channel_.redeliver(channel_input(), step_count_);
  redeliver_ = false;
  const bool movers = !cfg_.movers.empty() || !hand_idx_.empty();
  if (movers) advance_movers();
  else mover_obs_.clear();  // the last hand-flown drone may just have been given back
  phase_governor();
  if (!hand_idx_.empty()) silence_hand_flown();
  if (cfg_.use_governor) exchange();
  phase_physics();
  if (movers) mover_record();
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
    const FlightMode mode = modes_.mode(i);
    if (mode == FlightMode::Disarmed) {
      // Motors off: the reference follows the drone (its broadcast says where it really is).
      governor::reset(*gov_model_, gov_[i], measured_[i].p);
      gov_[i].last_msg.sender = i;
      gov_[i].last_msg.stamp = t;
      // ... and covers where it can fall to (docs/robustness.md §7).
      fall_message(measured_[i], cfg_.agents[i].params, cfg_.world.room.min.z(), cfg_.governor, gov_[i].last_msg);
      rec.gov = governor::Diagnostics{};
      rec.gov.v = rec.gov.r = measured_[i].p;
      rec.gov_seconds = 0.0;
      continue;
    }
    const Vec3 r_i = mode == FlightMode::Landing ? modes_.land_point(i) : targets_[i];
    if (on && hand_on_[i] && mode == FlightMode::Flying) {
      // Flown by hand (§15): outside the governor, the target through the bounds' limiter.
      hand_flown_reference(i, r_i);
      rec.gov = governor::Diagnostics{};
      rec.gov.v = gov_[i].v;
      rec.gov.r = r_i;
      rec.gov_seconds = 0.0;
      continue;
    }
    if (!on || hand_on_[i]) {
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
    in.inbox_refs = channel_.inbox(i);
    in.movers = mover_obs_;
    const std::uint64_t t0 = ticks_now();
    // Diagnostics go straight into this step's record (no per-agent copy later).
    governor::update(*gov_model_, gov_[i], in, &rec.gov);
    // In the last part of a landing the body goes below v: the broadcast covers the descent.
    if (mode == FlightMode::Landing && modes_.touching_down(i))
      touchdown_message(cfg_.world.room.min.z(), cfg_.governor, gov_[i].last_msg);
    rec.gov_seconds = ticks_to_seconds(t0, ticks_now());
  }
}

ChannelInput Simulation::channel_input() const { return ChannelInput{gov_model_.get(), gov_, states_}; }

void Simulation::exchange() { channel_.exchange(channel_input(), step_count_); }

const std::vector<governor::Message>& Simulation::inbox(int agent) const {
  const auto i = static_cast<std::size_t>(agent);
  if (inbox_copy_at_[i] != channel_.deliveries()) {
    std::vector<governor::Message>& c = inbox_copy_[i];
    c.clear();
    for (const governor::Message* m : channel_.inbox(agent)) c.push_back(*m);
    inbox_copy_at_[i] = channel_.deliveries();
  }
  return inbox_copy_[i];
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
    const FlightMode mode = modes_.mode(i);
    if (mode == FlightMode::Disarmed) {
      ctrl_[i] = control::ControlOutput{};
      ref_[i] = gov_[i].v;
      continue;
    }
    Vec3 ref = gov_[i].v;
    if (mode == FlightMode::Landing)
      ref = modes_.landing_reference(i, ref, measured_[i], floor_z, cfg_.agent_radius, cfg_.governor.zeta_w,
                                     cfg_.use_governor, dt_control_, channel_.inbox(i));
    ctrl_[i] = control::primary_control(cfg_.agents[i].params, cfg_.gains, measured_[i], ref);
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
    if (!cfg_.movers.empty()) mover_violations(time() + (s + 1) * dt_physics_, double(s + 1) / substeps_);
  }
  // Touch-down ends a landing: motors off.
  for (int i = 0; i < n; ++i) modes_.touch_down(i, states_[i].landed);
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
    rec.motors_off = modes_.disarmed(i);
    flag_inner_loop(ctrl_[i], cfg_.agents[i].params, cfg_.governor.motor_torque_reserve, record_.t, rec);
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
  const bool governed =
      cfg_.use_governor && modes_.mode(static_cast<std::size_t>(i)) == FlightMode::Flying && !hand_on_[i];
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
    if (x.landed || modes_.disarmed(i) || modes_.touching_down(i)) floor_cleared_[i] = 0;
    else if (floor_cleared_[i] == 0 && x.p.z() - floor_z >= R) floor_cleared_[i] = 1;
    else if (floor_cleared_[i] == 1 && x.v.z() <= 0.0) floor_cleared_[i] = 2;
    // Violations count the floor from the moment the body has cleared it; the clearance metric
    // from the end of the take-off climb (vertical speed ≤ 0 once cleared), since the clearance
    // at the instant of clearing is 0 by construction and every take-off would read as a near miss.
    const double c = cfg_.world.clearance(x.p, R, floor_cleared_[i] != 0);
    AgentRecord& rec = record_.agents[i];
    rec.wall_clearance = std::min(rec.wall_clearance, floor_cleared_[i] == 1 ? cfg_.world.clearance(x.p, R, false) : c);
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

}  // namespace derg::sim
