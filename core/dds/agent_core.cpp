// One agent's step, as sim::Simulation steps each agent (core/sim/simulation.cpp; docs/dds.md
// "Agents"). Each piece below is the per-agent part of the corresponding piece there; the
// lock-step tests compare the two runs' logs bit for bit, so a change to one that is not made
// to the other fails them.
#include "core/dds/agent_core.h"

#include "core/common/rng.h"
#include "core/common/tick_clock.h"
#include "core/sim/model_gap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace derg::dds {

namespace {

// The simulation's stream identifier for measurement noise (core/sim/simulation.cpp), so that
// agent i draws the same noise here as agent i there.
constexpr std::uint64_t kNoiseStream = 0x6E6F697365ull;  // "noise"

Quat yaw_quat(double yaw) { return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())); }

sim::SimConfig checked(const sim::SimConfig& cfg, int id) {
  if (const Error e = cfg.validate()) throw std::invalid_argument(e.str());
  // The adversarial error points away from the nearest hazard, other agents included, at the
  // step's start: one agent does not know the others' positions before its update.
  if (cfg.noise.mode == sim::NoiseMode::Adversarial &&
      (cfg.noise.position_bound > 0.0 || cfg.noise.velocity_bound > 0.0))
    throw std::invalid_argument(
        "noise.mode: adversarial needs every agent's position at the start of each step, which an agent of a "
        "distributed run does not have (gaussian and bias are supported; docs/dds.md \"Limits\")");
  if (id < 0 || id >= static_cast<int>(cfg.agents.size()))
    throw std::invalid_argument("agent id " + std::to_string(id) + " is not in [0, " +
                                std::to_string(cfg.agents.size()) + ")");
  return cfg;
}

// Initial state of agent j (sim::Simulation::reset()).
model::QuadState initial_state(const sim::SimConfig& cfg, std::size_t j) {
  const sim::AgentSetup& a = cfg.agents[j];
  model::QuadState s;
  s.p = a.p0;
  s.q = yaw_quat(a.yaw0);
  if (a.landed) {
    s.p.z() = cfg.world.room.min.z();
    s.landed = true;
  } else {
    s.f = a.params.hover_motors();
  }
  return s;
}

// Initial governor state and message of an agent at p (sim::Simulation::reset()).
governor::State initial_governor(const governor::Model& m, const Vec3& p, int sender) {
  governor::State g;
  governor::reset(m, g, p);
  governor::Message& msg = g.last_msg;
  msg.sender = sender;
  msg.stamp = 0.0;
  msg.v = msg.p = msg.p0 = msg.p1 = g.v;
  return g;
}

}  // namespace

bool command_supported(scenario::CommandKind k) {
  return k == scenario::CommandKind::Target || k == scenario::CommandKind::Land ||
         k == scenario::CommandKind::EmergencyStop;
}

std::vector<Broadcast> AgentCore::initial_broadcasts(const sim::SimConfig& cfg, const governor::Model& m) {
  std::vector<Broadcast> out(cfg.agents.size());
  for (std::size_t j = 0; j < out.size(); ++j) {
    const model::QuadState s = initial_state(cfg, j);
    out[j].gov = initial_governor(m, s.p, static_cast<int>(j));
    out[j].true_p = s.p;
    out[j].true_v = s.v;
  }
  return out;
}

AgentCore::AgentCore(const sim::SimConfig& cfg, int id)
    : cfg_(checked(cfg, id)),
      id_(id),
      n_(static_cast<int>(cfg_.agents.size())),
      channel_(cfg_.channel, 1.0 / cfg_.control_rate, cfg_.seed,
               sim::RadioOptions{cfg_.brute_force_neighbours, cfg_.deliver_all_in_radius}) {
  dt_ = 1.0 / cfg_.control_rate;
  substeps_ = static_cast<int>(std::lround(cfg_.physics_rate / cfg_.control_rate));
  dt_physics_ = dt_ / substeps_;
  Error err;
  model_ = governor::make_model(cfg_.governor, cfg_.world, cfg_.agents.front().params, cfg_.gains, cfg_.agent_radius,
                                err, dt_);
  if (!model_) throw std::invalid_argument("governor: " + err.str());
  const auto i = static_cast<std::size_t>(id_);
  x_ = initial_state(cfg_, i);
  floor_cleared_ = cfg_.agents[i].landed ? 0 : 2;
  target_ = x_.p;
  gov_ = initial_governor(*model_, x_.p, id_);
  measured_ = x_;
  modes_.reset(1);
  stall_target_ = Vec3::Constant(std::nan(""));
  channel_.reset(n_);
  all_gov_.resize(static_cast<std::size_t>(n_));
  all_x_.resize(static_cast<std::size_t>(n_));
  sub_p_.assign(static_cast<std::size_t>(substeps_), x_.p);
  if (cfg_.use_governor) {
    // Every inbox starts with every agent's initial reference (sim::Simulation::reset()).
    const std::vector<Broadcast> init = initial_broadcasts(cfg_, *model_);
    for (std::size_t j = 0; j < init.size(); ++j) {
      all_gov_[j] = init[j].gov;
      all_x_[j] = initial_state(cfg_, j);
    }
    channel_.seed(sim::ChannelInput{model_.get(), all_gov_, all_x_}, 0);
  }
}

AgentCore::~AgentCore() = default;

Error AgentCore::apply(const scenario::TargetCommand& c) {
  if (c.agent != id_) {
    return Error{"command for agent " + std::to_string(c.agent) + " given to agent " + std::to_string(id_)};
  }
  switch (c.kind) {
    case scenario::CommandKind::Target:
      if (!c.r.allFinite()) {
        return Error{"target of agent " + std::to_string(c.agent) + " refused (not finite)"};
      }
      target_ = c.r;
      return {};
    case scenario::CommandKind::Land: {
      // sim::Simulation::land()
      const Vec3 v = gov_.started ? gov_.v : x_.p;
      if (modes_.start_landing(0, v, cfg_.world.room.min.z())) target_ = modes_.land_point(0);
      return {};
    }
    case scenario::CommandKind::EmergencyStop:
      modes_.stop(0);
      return {};
    default:
      return Error{"this command kind is not carried over DDS (targets, land and emergency stop are)"};
  }
}

Broadcast AgentCore::governor_phase() {
  // Measured state (sim::Simulation::step()).
  measured_ = x_;
  const sim::NoiseConfig& nz = cfg_.noise;
  if (nz.mode == sim::NoiseMode::Bias && (nz.position_bound > 0.0 || nz.velocity_bound > 0.0)) {
    // The simulation's bias direction (sim::Simulation::error_direction()): a slowly turning
    // horizontal direction tilted 30° up, its phase set by the agent index.
    const double th = 2.0 * M_PI * (time() / nz.bias_period + 0.618034 * id_);
    const Vec3 u(std::cos(th) * 0.8660254, std::sin(th) * 0.8660254, 0.5);
    measured_.p += nz.position_bound * u;
    measured_.v += nz.velocity_bound * u;
  } else if (nz.mode == sim::NoiseMode::Gaussian && (nz.position_std > 0.0 || nz.velocity_std > 0.0)) {
    for (int a = 0; a < 3; ++a) {
      const std::uint64_t base = hash_u64(cfg_.seed, kNoiseStream, static_cast<std::uint64_t>(id_), step_);
      const double np = standard_normal(hash_u64(base, 2 * a), hash_u64(base, 2 * a + 1));
      const double nv = standard_normal(hash_u64(base, 2 * a + 6), hash_u64(base, 2 * a + 7));
      measured_.p[a] += cfg_.noise.position_std * np;
      measured_.v[a] += cfg_.noise.velocity_std * nv;
    }
  }
  // The governor update (sim::Simulation::phase_governor()).
  const double t = time();
  const sim::FlightMode mode = modes_.mode(0);
  if (mode == sim::FlightMode::Disarmed) {
    governor::reset(*model_, gov_, measured_.p);
    gov_.last_msg.sender = id_;
    gov_.last_msg.stamp = t;
    sim::fall_message(measured_, cfg_.agents[static_cast<std::size_t>(id_)].params, cfg_.world.room.min.z(),
                      cfg_.governor, gov_.last_msg);
    rec_.gov = governor::Diagnostics{};
    rec_.gov.v = rec_.gov.r = measured_.p;
    rec_.gov_seconds = 0.0;
  } else {
    const Vec3 r = mode == sim::FlightMode::Landing ? modes_.land_point(0) : target_;
    if (!cfg_.use_governor) {
      gov_.v = r;
      if (mode == sim::FlightMode::Landing) gov_.v.z() = measured_.p.z();
      rec_.gov = governor::Diagnostics{};
      rec_.gov.v = rec_.gov.r = gov_.v;
      rec_.gov_seconds = 0.0;
    } else {
      governor::Input in;
      in.id = id_;
      in.t = t;
      in.Ts = dt_;
      in.x = &measured_;
      in.r = r;
      in.inbox_refs = current_inbox();
      const std::uint64_t t0 = ticks_now();
      governor::update(*model_, gov_, in, &rec_.gov);
      if (mode == sim::FlightMode::Landing && modes_.touching_down(0))
        sim::touchdown_message(cfg_.world.room.min.z(), cfg_.governor, gov_.last_msg);
      rec_.gov_seconds = ticks_to_seconds(t0, ticks_now());
    }
  }
  return Broadcast{gov_, x_.p, x_.v};
}

void AgentCore::exchange(std::span<const Broadcast> all) {
  for (std::size_t j = 0; j < all.size() && j < all_gov_.size(); ++j) {
    all_gov_[j] = all[j].gov;
    all_x_[j].p = all[j].true_p;
    all_x_[j].v = all[j].true_v;
  }
  channel_.exchange(sim::ChannelInput{model_.get(), all_gov_, all_x_}, step_);
}

std::span<const governor::Message* const> AgentCore::current_inbox() const {
  if (external_) return ext_;
  return channel_.inbox(id_);
}

void AgentCore::set_inbox(std::span<const governor::Message> msgs) {
  external_ = true;
  ext_msgs_.assign(msgs.begin(), msgs.end());
  ext_.clear();
  for (const governor::Message& m : ext_msgs_) ext_.push_back(&m);
}

void AgentCore::physics_phase() {
  const double floor_z = cfg_.world.room.min.z();
  const double R = cfg_.agent_radius;
  const sim::AgentSetup& setup = cfg_.agents[static_cast<std::size_t>(id_)];
  rec_.nearest = 1e9;
  rec_.nearest_id = -1;
  rec_.wall_clearance = 1e9;
  rec_.violation = false;
  // Controller (sim::Simulation::phase_physics()).
  Vec3 ref = gov_.v;
  if (modes_.mode(0) == sim::FlightMode::Disarmed) {
    ctrl_ = control::ControlOutput{};
  } else {
    if (modes_.mode(0) == sim::FlightMode::Landing)
      ref = modes_.landing_reference(0, ref, measured_, floor_z, R, cfg_.governor.zeta_w, cfg_.use_governor, dt_,
                                     current_inbox());
    ctrl_ = control::primary_control(setup.params, cfg_.gains, measured_, ref);
  }
  // Physics substeps and this agent's wall checks (sim::Simulation::detect_violations()).
  wall_violations_ = 0;
  for (int s = 0; s < substeps_; ++s) {
    model::rk4_step(setup.params, ctrl_.f_cmd, dt_physics_, floor_z, x_);
    if (x_.landed || modes_.disarmed(0) || modes_.touching_down(0)) floor_cleared_ = 0;
    else if (floor_cleared_ == 0 && x_.p.z() - floor_z >= R) floor_cleared_ = 1;
    else if (floor_cleared_ == 1 && x_.v.z() <= 0.0) floor_cleared_ = 2;
    const double c = cfg_.world.clearance(x_.p, R, floor_cleared_ != 0);
    rec_.wall_clearance = std::min(rec_.wall_clearance, floor_cleared_ == 1 ? cfg_.world.clearance(x_.p, R, false) : c);
    if (c < 0.0) {
      rec_.violation = true;
      ++wall_violations_;
    }
    sub_p_[static_cast<std::size_t>(s)] = x_.p;
  }
  modes_.touch_down(0, x_.landed);
  // The record.
  const double t_end = time() + dt_;
  rec_.p = x_.p;
  rec_.vel = x_.v;
  rec_.q = x_.q;
  rec_.w = x_.w;
  rec_.v = ref;
  rec_.r = target_;
  rec_.f = x_.f;
  rec_.f_cmd = ctrl_.f_cmd;
  rec_.thrust_cmd = ctrl_.thrust;
  rec_.saturated = ctrl_.saturated;
  rec_.landed = x_.landed;
  rec_.motors_off = modes_.disarmed(0);
  sim::flag_inner_loop(ctrl_, setup.params, cfg_.governor.motor_torque_reserve, t_end, rec_);
  // Stall (sim::Simulation::update_stall()).
  const sim::StallConfig& sc = cfg_.stall;
  const bool flying = cfg_.use_governor && modes_.mode(0) == sim::FlightMode::Flying;
  const Vec3& r = rec_.gov.r_clamped;
  const double d = (gov_.v - r).norm();
  if (!flying || !(d > sc.away) || r != stall_target_ || d < stall_best_ - sc.progress) {
    stall_target_ = r;
    stall_best_ = d;
    stall_since_ = t_end;
  }
  rec_.stalled_for = t_end - stall_since_;
  rec_.stalled = rec_.stalled_for > sc.time;
  ++step_;
}

}  // namespace derg::dds
