#include "core/scenario/session.h"

#include <algorithm>
#include <chrono>

namespace derg::scenario {

std::unique_ptr<Session> Session::create(const Scenario& sc, SessionOptions opt, Error& err) {
  std::unique_ptr<sim::Simulation> sim = sim::Simulation::create(sc.sim, err);
  if (!sim) return nullptr;
  return std::unique_ptr<Session>(new Session(sc, std::move(opt), std::move(sim)));
}

Session::Session(const Scenario& sc, SessionOptions opt)
    : Session(sc, std::move(opt), std::make_unique<sim::Simulation>(sc.sim)) {}

Session::Session(const Scenario& sc, SessionOptions opt, std::unique_ptr<sim::Simulation> sim)
    : sim_(std::move(sim)),
      base_(sc.sim),
      script_cmds_(opt.use_script ? sc.script : std::vector<TargetCommand>{}),
      script_(script_cmds_),
      inputs_(std::move(opt.inputs)) {
  std::vector<std::string> names;
  for (const sim::AgentSetup& ag : sc.sim.agents) names.push_back(ag.name);
  metrics_.start(names, sc.outputs.settle_tolerance, sim_->config().control_rate, sim_->targets());
}

void Session::reset() {
  const bool was_on = script_on_;
  sim_->reset();
  script_.rewind();
  inputs_.rewind();
  recorded_.clear();
  metrics_.clear(sim_->targets());  // targets before any command
  script_on_ = true;
  // Governor settings changed during the session stay in force; they start the new recording
  // (at 0), so that it replays from the scenario's own settings to the same states.
  const sim::SimConfig& now = sim_->config();
  for (const TargetCommand& c : governor_changes(0.0, base_, base_.use_governor, now.governor, now.use_governor)) {
    recorded_.push_back(c);
    if (rec_) (void)rec_->record(c);  // a failed write does not stop the session
  }
  // The gate stays closed across a reset, as a recorded `0,script,off` after the script's
  // commands of time 0 (which a replay applies before it reads that line).
  if (!was_on) set_script(false);
}

int Session::apply_script_due() {
  if (!script_on_) return 0;
  const int k = script_.apply_due(*sim_, rec_);
  metrics_.count_commands(static_cast<std::uint64_t>(k));
  return k;
}

int Session::apply_due() {
  int k = apply_script_due();
  // A replayed `script,off` closes the gate; `script,on` opens it and applies the backlog.
  const int m = inputs_.apply_due(*sim_, rec_, [&](const TargetCommand& c) {
    if (c.kind != CommandKind::Script) return;
    script_on_ = c.value != 0.0;
    k += apply_script_due();
  });
  metrics_.count_commands(static_cast<std::uint64_t>(m));
  return k + m;
}

Error Session::command(TargetCommand c) {
  apply_due();
  c.t = sim_->time();
  if (Error e = apply_command(*sim_, c)) return e;
  if (c.kind == CommandKind::Script) {
    set_script(c.value != 0.0);
    return {};
  }
  recorded_.push_back(c);
  if (rec_) (void)rec_->record(c);  // a failed write does not refuse the command
  metrics_.count_commands(1);
  return {};
}

void Session::set_script(bool on) {
  if (on == script_on_) return;
  apply_due();
  script_on_ = on;
  const TargetCommand c = script_command(sim_->time(), on);
  recorded_.push_back(c);
  if (rec_) (void)rec_->record(c);  // a failed write does not stop the session
  if (on) apply_script_due();
}

void Session::step() {
  apply_due();
  const double t_start = sim_->time();
  const auto s0 = std::chrono::steady_clock::now();
  sim_->step();
  const double st = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
  metrics_.observe(sim_->record(), t_start, st);
}

void RunMetrics::observe(const sim::StepRecord& r, double t_start, double step_seconds) {
  ++acc_.steps;
  step_sum_ += step_seconds;
  acc_.step_time_max = std::max(acc_.step_time_max, step_seconds);
  const int n = static_cast<int>(acc_.per_agent.size());
  acc_.violations += r.violations.size();
  acc_.min_separation = std::min(acc_.min_separation, r.min_separation);
  acc_.min_clearance = std::min(acc_.min_clearance, r.min_clearance);
  acc_.movers = static_cast<int>(r.movers.size());
  acc_.mover_bound_exceeded += static_cast<std::uint64_t>(r.movers_exceeding);
  acc_.mover_cornered += static_cast<std::uint64_t>(r.movers_cornered);
  acc_.min_mover_clearance = std::min(acc_.min_mover_clearance, r.min_mover_clearance);
  for (const sim::Violation& v : r.violations) {
    if (v.a >= 0 && v.a < n) ++acc_.per_agent[static_cast<std::size_t>(v.a)].violations;
    if (v.b >= 0 && v.b < n) ++acc_.per_agent[static_cast<std::size_t>(v.b)].violations;
  }
  const double tol = acc_.settle_tolerance;
  double gov_step = 0.0;
  int stalled = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    const sim::AgentRecord& a = r.agents[i];
    AgentSummary& as = acc_.per_agent[i];
    // Stalls (docs/theory.md §14): an episode starts when the flag turns on.
    if (a.stalled) {
      ++stalled;
      as.stall_time += 1.0 / rate_;
      if (!was_stalled_[i]) ++as.stalls;
    }
    was_stalled_[i] = a.stalled;
    as.torque_reserve_steps += a.torque_reserve_exceeded;
    as.thrust_axis_steps += a.thrust_axis_exceeded;
    as.min_separation = std::min(as.min_separation, a.nearest);
    as.min_clearance = std::min(as.min_clearance, a.wall_clearance);
    gov_sum_[i] += a.gov_seconds;
    as.gov_time_max = std::max(as.gov_time_max, a.gov_seconds);
    gov_step += a.gov_seconds;
    // Settling: a target change opens a new interval.
    SettleTrack& tr = settle_[i];
    if (a.r != prev_r_[i]) {
      prev_r_[i] = a.r;
      close_settle(tr, as);
      tr.active = true;
      tr.r = a.r;
      tr.t_change = t_start;
      tr.last_outside = -1.0;
    }
    if (tr.active) {
      tr.inside = (a.p - tr.r).norm() <= tol;
      if (!tr.inside) tr.last_outside = r.t;
    }
  }
  gov_all_sum_ += gov_step;
  acc_.gov_step_max = std::max(acc_.gov_step_max, gov_step);
  acc_.stalled_max = std::max(acc_.stalled_max, stalled);
}

void RunMetrics::close_settle(const SettleTrack& st, AgentSummary& a) {
  if (!st.active) return;
  Settle s;
  s.t_change = st.t_change;
  s.target = st.r;
  if (st.inside) s.time = st.last_outside < 0.0 ? 0.0 : st.last_outside - st.t_change;
  a.settles.push_back(s);
}

RunSummary RunMetrics::summary(double sim_time) const {
  RunSummary out = acc_;
  const std::uint64_t steps = acc_.steps;
  const int n = static_cast<int>(acc_.per_agent.size());
  out.sim_time = sim_time;
  out.control_period = 1.0 / rate_;
  if (steps > 0) {
    out.step_time_mean = step_sum_ / static_cast<double>(steps);
    out.gov_step_mean = gov_all_sum_ / static_cast<double>(steps);
    if (n > 0) out.gov_time_mean = gov_all_sum_ / (static_cast<double>(steps) * n);
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    AgentSummary& as = out.per_agent[i];
    if (steps > 0) as.gov_time_mean = gov_sum_[i] / static_cast<double>(steps);
    out.gov_time_max = std::max(out.gov_time_max, as.gov_time_max);
    out.stalls += as.stalls;
    out.stall_time += as.stall_time;
    out.torque_reserve_steps += as.torque_reserve_steps;
    out.thrust_axis_steps += as.thrust_axis_steps;
    close_settle(settle_[i], as);
  }
  return out;
}

void RunMetrics::start(const std::vector<std::string>& names, double settle_tolerance, double control_rate,
                       const std::vector<Vec3>& targets) {
  rate_ = control_rate;
  acc_ = RunSummary{};
  acc_.agents = static_cast<int>(names.size());
  acc_.settle_tolerance = settle_tolerance;
  acc_.per_agent.resize(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) acc_.per_agent[i].name = names[i];
  clear(targets);
}

void RunMetrics::clear(const std::vector<Vec3>& targets) {
  const std::size_t n = acc_.per_agent.size();
  RunSummary fresh;
  fresh.agents = acc_.agents;
  fresh.settle_tolerance = acc_.settle_tolerance;
  fresh.per_agent.resize(n);
  for (std::size_t i = 0; i < n; ++i) fresh.per_agent[i].name = acc_.per_agent[i].name;
  acc_ = std::move(fresh);
  settle_.assign(n, SettleTrack{});
  gov_sum_.assign(n, 0.0);
  was_stalled_.assign(n, 0);
  prev_r_ = targets;
  step_sum_ = gov_all_sum_ = 0.0;
}

std::size_t RunMetrics::heap_bytes() const {
  std::size_t b = acc_.per_agent.capacity() * sizeof(AgentSummary) + settle_.capacity() * sizeof(SettleTrack) +
                  gov_sum_.capacity() * sizeof(double) + was_stalled_.capacity() + prev_r_.capacity() * sizeof(Vec3);
  for (const AgentSummary& a : acc_.per_agent) b += a.settles.capacity() * sizeof(Settle);
  return b;
}

RunSummary Session::summary() const { return metrics_.summary(sim_->time()); }

}  // namespace derg::scenario

namespace derg::scenario {

std::size_t SessionSnapshot::bytes() const { return sizeof(*this) - sizeof(sim) + sim.bytes() + metrics.heap_bytes(); }

void Session::save(SessionSnapshot& o) const {
  sim_->save(o.sim);
  o.script_next = script_.position();
  o.inputs_next = inputs_.position();
  o.script_on = script_on_;
  o.recorded = recorded_.size();
  o.last_recorded = recorded_.empty() ? TargetCommand{} : recorded_.back();
  o.recorder = rec_;
  o.recorder_lines = rec_ ? rec_->count() : 0;
  o.metrics = metrics_;
}

Error Session::restore(const SessionSnapshot& s, std::string& warning) {
  warning.clear();
  const std::size_t n = metrics_.agents();
  if (s.metrics.agents() != n)
    return Error{"snapshot of " + std::to_string(s.metrics.agents()) + " agents does not fit a session of " +
                 std::to_string(n)};
  // The commands recorded up to the snapshot must still be this session's: a snapshot taken in a
  // future that a restore to an earlier instant left has commands the session no longer holds.
  auto same = [](const TargetCommand& a, const TargetCommand& b) {
    return a.t == b.t && a.kind == b.kind && a.agent == b.agent && a.r == b.r && a.setting == b.setting &&
           a.value == b.value;
  };
  if (s.recorded > recorded_.size() || (s.recorded > 0 && !same(recorded_[s.recorded - 1], s.last_recorded))) {
    return Error{"snapshot at t = " + std::to_string(s.time()) +
                 " s is not on this session's timeline (its recorded commands were discarded)"};
  }
  if (rec_ && s.recorder == rec_ && s.recorder_lines > rec_->count()) {
    return Error{"snapshot at t = " + std::to_string(s.time()) + " s has more recorder lines than the recorder"};
  }
  if (Error e = sim_->restore(s.sim)) return e;
  // Later commands belong to a flight that will not be flown: dropped from the recording.
  if (rec_ && s.recorder == rec_) {
    if (const Error e = rec_->truncate(s.recorder_lines)) warning = e.message;  // restored all the same
  }
  recorded_.resize(s.recorded);
  script_.seek(s.script_next);
  inputs_.seek(s.inputs_next);
  script_on_ = s.script_on;
  metrics_ = s.metrics;
  return {};
}

}  // namespace derg::scenario
