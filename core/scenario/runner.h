// Headless run of a scenario: steps a Session (session.h: target script, recorded inputs, the
// script gate and the run's metrics) to the scenario's duration and writes log.csv and
// summary.json (docs/scenario-format.md "Outputs"). The `derg run` command and the tests are
// thin shells over run_scenario().
#pragma once

#include "core/common/error.h"
#include "core/scenario/inputs.h"
#include "core/scenario/scenario.h"
#include "core/scenario/session.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace derg::scenario {

struct RunOptions {
  std::string out_dir;     // where log.csv / summary.json go; "" writes nothing
  bool use_script = true;  // apply the scenario's target script (and take-off)
  std::vector<TargetCommand>
      inputs;  // recorded commands (targets, governor, land, stop, arm), applied after the script's each step
  std::string record_inputs;  // if set: file recording every command applied (inputs.h)
  // Called with the fraction done (0..1), at most about 200 times per run.
  std::function<void(double)> progress;
  // Frame sink: called at t = 0 and then after the first step ending at or after each k / fps.
  double frame_fps = 0.0;  // Hz; ≤ 0 disables frames
  // An error from it stops the run and is run_scenario()'s error.
  std::function<Error(const sim::Simulation&)> on_frame;
  // Called once with the simulation after the last step (e.g. to compare final states).
  std::function<void(const sim::Simulation&)> on_finish;
};

// Runs sc with opts; fills out. An error when the simulation cannot be built or an output cannot
// be written (outputs are then left untouched: files are written to temporary names and renamed
// at the end).
Error run_scenario(const Scenario& sc, const RunOptions& opts, RunSummary& out);

// summary.json text for a run (deterministic fields first; timing fields are wall-clock).
std::string summary_json(const RunSummary& s);
// A short human-readable summary (a few lines).
std::string summary_text(const RunSummary& s);
// The CSV header of log.csv: motor columns f1_N … f<motors>_N (4 for the quadrotors, 6 for the
// hexrotor, docs/scenario-format.md "log.csv").
std::string log_csv_header(int motors = 4);
// Appends the log.csv row of agent i at time t (s) from its step record, with `motors` motor columns.
void append_log_row(std::string& s, const sim::AgentRecord& a, double t, int i, int motors = 4);

}  // namespace derg::scenario
