// Headless run of a scenario: applies the target script and recorded inputs at their steps,
// steps the simulation to the scenario's duration, writes log.csv and summary.json
// (docs/scenario-format.md "Outputs") and gathers the run's metrics. The `derg run` command and
// the tests are thin shells over run_scenario().
#pragma once

#include "core/scenario/inputs.h"
#include "core/scenario/scenario.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace derg::scenario {

struct RunOptions {
  std::string out_dir;                  // where log.csv / summary.json go; "" writes nothing
  bool use_script = true;               // apply the scenario's target script (and take-off)
  std::vector<TargetCommand> inputs;    // recorded commands (targets, governor, land, stop, arm), applied after the script's each step
  std::string record_inputs;            // if set: file recording every command applied (inputs.h)
  // Called with the fraction done (0..1), at most about 200 times per run.
  std::function<void(double)> progress;
  // Frame sink: called at t = 0 and then after the first step ending at or after each k / fps.
  double frame_fps = 0.0;  // Hz; ≤ 0 disables frames
  std::function<bool(const sim::Simulation&, std::string& error)> on_frame;
  // Called once with the simulation after the last step (e.g. to compare final states).
  std::function<void(const sim::Simulation&)> on_finish;
};

// Settling after one target change of one agent.
struct Settle {
  double t_change = 0.0;         // start time of the step the new target took effect, s
  Vec3 target = Vec3::Zero();    // the new target, m
  std::optional<double> time;    // time from the change until ‖p − r‖ ≤ tol for good, s; none: never
};

struct AgentSummary {
  std::string name;
  double min_separation = 1e9;   // smallest centre distance to any other agent, m
  double min_clearance = 1e9;    // smallest body clearance to walls and obstacles, m
  std::uint64_t violations = 0;  // violation events involving this agent
  double gov_time_mean = 0.0;    // wall time of one governor update, s
  double gov_time_max = 0.0;     // s
  std::vector<Settle> settles;   // one per target change
};

struct RunSummary {
  std::string scenario;          // scenario name
  std::string source;            // scenario file
  int agents = 0;
  std::uint64_t steps = 0;       // control steps run
  double sim_time = 0.0;         // simulated time, s
  double wall_time = 0.0;        // wall-clock time of the stepping loop, s
  double real_time_factor = 0.0; // sim_time / wall_time
  double step_time_mean = 0.0, step_time_max = 0.0;  // wall time of one sim.step(), s
  double gov_time_mean = 0.0, gov_time_max = 0.0;    // one agent's governor update, s
  double gov_step_mean = 0.0, gov_step_max = 0.0;    // all agents' governor updates in one step, s
  std::uint64_t violations = 0;  // violation events (pairs or agent-room), whole run
  double min_separation = 1e9;   // m
  double min_clearance = 1e9;    // m
  double settle_tolerance = 0.05;  // m
  std::uint64_t commands_applied = 0;
  std::uint64_t log_rows = 0;
  std::vector<AgentSummary> per_agent;
};

// Runs sc with opts; fills out. Returns false with `error` when the simulation cannot be built or
// an output cannot be written (outputs are then left untouched: files are written to temporary
// names and renamed at the end).
bool run_scenario(const Scenario& sc, const RunOptions& opts, RunSummary& out, std::string& error);

// summary.json text for a run (deterministic fields first; timing fields are wall-clock).
std::string summary_json(const RunSummary& s);
// A short human-readable summary (a few lines).
std::string summary_text(const RunSummary& s);
// The CSV header of log.csv.
std::string log_csv_header();

}  // namespace derg::scenario
