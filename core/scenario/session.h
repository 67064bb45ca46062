// One run of a scenario, stepped by one function: the simulation, the scenario's target script,
// recorded inputs being replayed, the script gate (`t,script,off|on`), operator commands given
// live, an optional input recorder and the run's metrics. The headless runner (runner.h), the GUI
// and the GUI's DSM comparison all drive a Session, so a session recorded in the GUI replays
// through `derg run --inputs` to the same states: both apply the same commands in the same order
// before the same steps.
//
// Order of commands before each step (and before an operator command): the script's due commands
// (while the gate is open), then the due recorded inputs; a `script,on` among them applies the
// script's backlog at once. A command of time t applies before the first step whose start time
// is ≥ t (CommandQueue).
#pragma once

#include "core/scenario/inputs.h"
#include "core/scenario/scenario.h"
#include "core/sim/simulation.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace derg::scenario {

// Settling after one target change of one agent.
struct Settle {
  double t_change = 0.0;       // start time of the step the new target took effect, s
  Vec3 target = Vec3::Zero();  // the new target, m
  std::optional<double> time;  // time from the change until ‖p − r‖ ≤ tol for good, s; none: never
};

struct AgentSummary {
  std::string name;
  double min_separation = 1e9;   // smallest centre distance to any other agent, m
  double min_clearance = 1e9;    // smallest body clearance to walls and obstacles, m
  std::uint64_t violations = 0;  // violation events involving this agent
  double gov_time_mean = 0.0;    // wall time of one governor update, s
  double gov_time_max = 0.0;     // s
  std::uint64_t stalls = 0;      // stall episodes (sim::AgentRecord::stalled turning on)
  double stall_time = 0.0;       // time spent stalled, s
  // Inner-loop diagnostics (sim::AgentRecord, docs/robustness.md §5): steps flagged.
  std::uint64_t torque_reserve_steps = 0;  // steps with torque_reserve_exceeded
  std::uint64_t thrust_axis_steps = 0;     // steps with thrust_axis_exceeded
  std::vector<Settle> settles;             // one per target change
};

struct RunSummary {
  std::string scenario;  // scenario name
  std::string source;    // scenario file
  int agents = 0;
  std::uint64_t steps = 0;                           // control steps run
  double sim_time = 0.0;                             // simulated time, s
  double wall_time = 0.0;                            // wall-clock time of the stepping loop, s
  double real_time_factor = 0.0;                     // sim_time / wall_time
  double step_time_mean = 0.0, step_time_max = 0.0;  // wall time of one sim.step(), s
  double gov_time_mean = 0.0, gov_time_max = 0.0;    // one agent's governor update, s
  double gov_step_mean = 0.0, gov_step_max = 0.0;    // all agents' governor updates in one step, s
  std::uint64_t violations = 0;                      // violation events (pairs or agent-room), whole run
  double min_separation = 1e9;                       // m
  double min_clearance = 1e9;                        // m
  std::uint64_t stalls = 0;                          // stall episodes of all agents (docs/theory.md §14)
  double stall_time = 0.0;                           // agent-seconds spent stalled, s
  int stalled_max = 0;                               // most agents stalled at once
  std::uint64_t torque_reserve_steps = 0;            // agent-steps with torque_reserve_exceeded (robustness §5)
  std::uint64_t thrust_axis_steps = 0;               // agent-steps with thrust_axis_exceeded (robustness §5)
  double control_period = 0.002;                     // s, to turn the step counts into agent-seconds
  int movers = 0;                                    // people and hand-flown drones (docs/theory.md §15)
  std::uint64_t mover_bound_exceeded = 0;            // mover-steps faster than the stated bound
  std::uint64_t mover_cornered = 0;                  // agent-steps cornered by a mover (§15 case 2)
  double min_mover_clearance = 1e9;                  // governed body to mover body, m
  double settle_tolerance = 0.05;                    // m
  std::uint64_t commands_applied = 0;
  std::uint64_t log_rows = 0;
  std::vector<AgentSummary> per_agent;
};

// The metrics of a run, fed one step record per control step: extrema and counts, violations,
// stalls, settling after each target change, governor and step times. Session keeps one; so does
// the DDS coordinator (core/dds/swarm_record.h), so summary.json means the same for both. Plain
// data: a copy is a snapshot (SessionSnapshot).
class RunMetrics {
 public:
  // Sized for agents named `names`; `targets`: their targets before any command.
  void start(const std::vector<std::string>& names, double settle_tolerance, double control_rate,
             const std::vector<Vec3>& targets);
  // Cleared, same agents; `targets` as in start().
  void clear(const std::vector<Vec3>& targets);
  void count_commands(std::uint64_t k) { acc_.commands_applied += k; }
  // The record of a step that started at t_start (s) and took step_seconds of wall time.
  void observe(const sim::StepRecord& r, double t_start, double step_seconds);
  // Means filled and open settling intervals closed, for sim_time s simulated (scenario,
  // source, wall_time, real_time_factor and log_rows are the caller's).
  RunSummary summary(double sim_time) const;
  const RunSummary& running() const { return acc_; }  // extrema and counts so far
  std::size_t agents() const { return acc_.per_agent.size(); }
  std::size_t heap_bytes() const;  // memory held beyond sizeof(RunMetrics), bytes

 private:
  // From a target change, the last step end at which ‖p − r‖ > tol.
  struct SettleTrack {
    bool active = false;
    Vec3 r = Vec3::Zero();
    double t_change = 0.0;
    double last_outside = -1.0;  // end time of the last step outside the tolerance (< 0: none)
    bool inside = false;         // inside at the latest step
  };
  static void close_settle(const SettleTrack& st, AgentSummary& a);

  double rate_ = 500.0;  // control rate, Hz
  RunSummary acc_;       // extrema and counts; means are filled by summary()
  std::vector<SettleTrack> settle_;
  std::vector<double> gov_sum_;    // per agent, s
  std::vector<char> was_stalled_;  // per agent: stalled at the latest step
  std::vector<Vec3> prev_r_;       // targets after the latest step
  double step_sum_ = 0.0, gov_all_sum_ = 0.0;
};

// The state of a Session between two steps (docs/history.md): the simulation's snapshot, where
// the script and the replayed inputs are, the gate, how many operator commands and recorder
// lines there were, and the metrics. Plain data; saving into the same object reuses its buffers.
struct SessionSnapshot {
  sim::SimSnapshot sim;
  std::size_t script_next = 0, inputs_next = 0;  // next command of each queue
  bool script_on = true;
  std::size_t recorded = 0;                 // recorded().size()
  TargetCommand last_recorded;              // recorded()[recorded − 1] (checks the timeline)
  const InputRecorder* recorder = nullptr;  // the recorder at the time, and its line count
  std::size_t recorder_lines = 0;
  RunMetrics metrics;
  double time() const { return sim.record.t; }  // (0 before the first step)
  std::size_t bytes() const;                    // memory held, bytes
};

struct SessionOptions {
  bool use_script = true;             // the scenario's target script (and take-off) is played
  std::vector<TargetCommand> inputs;  // recorded commands replayed at their times
};

class Session {
 public:
  // A session over the simulation of sc.sim, or null with `err` when the simulation cannot be
  // built (sim::Simulation::create). The script gate starts open.
  static std::unique_ptr<Session> create(const Scenario& sc, SessionOptions opt, Error& err);
  // For a scenario whose sc.sim is known to be valid (a loaded scenario is): an invalid one is a
  // programming error (sim::Simulation's constructor aborts, docs/errors.md).
  explicit Session(const Scenario& sc, SessionOptions opt = {});
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  sim::Simulation& sim() { return *sim_; }
  const sim::Simulation& sim() const { return *sim_; }

  // One control step: the commands due now (apply_due), sim.step(), then the step's metrics.
  void step();
  // Applies the commands due now: the script's (gate open), then the recorded inputs'. Returns
  // the number applied. step() and command() call it first.
  int apply_due();
  // An operator command given now: the due commands first, then c with its t replaced by the
  // simulation time. Recorded (recorded()) when the simulation accepts it; an error if not.
  Error command(TargetCommand c);
  // Opens or closes the script gate now, as a recorded `script,on|off` command: the script's due
  // commands first (while open), and on opening its backlog at once. No-op when unchanged.
  void set_script(bool on);
  bool script_on() const { return script_on_; }

  // Every applied command (script, inputs, operator) is also written to `rec` (null: none), with
  // the time it took effect. The recorder must outlive its use here.
  void set_recorder(InputRecorder* rec) { rec_ = rec; }

  // Back to time 0: the simulation reset (its governor settings stay), script and inputs from
  // their start, metrics cleared, the operator recording restarted with the governor settings
  // that differ from the scenario's and, if closed, the gate (all at time 0).
  void reset();

  // The whole state between two steps into `out`, and back (docs/history.md). Stepping on from a
  // restored snapshot gives bit for bit what stepping on from where it was taken gave, for the
  // same commands. restore() discards the operator commands recorded after the snapshot (in
  // recorded() and in the recorder's file, when it is the same recorder), so a saved recording
  // replays the flight finally flown. An error when the snapshot is not of this session (agent
  // count) or of a future it has left (recorded after a later restore to an earlier instant),
  // the session unchanged; `warning` is set when the recorder's file could not be cut (the
  // session is restored all the same).
  void save(SessionSnapshot& out) const;
  Error restore(const SessionSnapshot& s, std::string& warning);

  // Operator commands (command(), set_script()) with the simulation time they were applied at.
  const std::vector<TargetCommand>& recorded() const { return recorded_; }
  // Metrics so far, means computed and open settling intervals closed (scenario, source,
  // wall_time, real_time_factor and log_rows are the caller's).
  RunSummary summary() const;
  // Running extrema of the whole session (cheap, for per-frame display).
  std::uint64_t violations() const { return metrics_.running().violations; }
  double min_separation() const { return metrics_.running().min_separation; }
  double min_clearance() const { return metrics_.running().min_clearance; }
  std::uint64_t steps() const { return metrics_.running().steps; }

 private:
  Session(const Scenario& sc, SessionOptions opt, std::unique_ptr<sim::Simulation> sim);
  int apply_script_due();

  std::unique_ptr<sim::Simulation> sim_;
  sim::SimConfig base_;  // the scenario's configuration (governor settings at the start)
  std::vector<TargetCommand> script_cmds_;
  CommandQueue script_, inputs_;
  bool script_on_ = true;
  InputRecorder* rec_ = nullptr;
  std::vector<TargetCommand> recorded_;

  RunMetrics metrics_;
};

}  // namespace derg::scenario
