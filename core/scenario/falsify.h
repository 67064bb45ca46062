// Falsifier: searches operator inputs (target jumps, drags through walls, obstacles and
// neighbours, swaps) that minimise the smallest safety margin of a run, and returns the worst case
// found as recorded inputs (inputs.h) that `derg run SCENARIO --inputs FILE` replays bit for bit
// (docs/scenario-format.md "Falsifier"). Every candidate is one run_scenario() call.
#pragma once

#include "core/common/error.h"
#include "core/scenario/runner.h"
#include "core/scenario/scenario.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace derg::scenario {

// The smallest safety margin over a run and where it occurred.
//   margin = min over steps of min(pair centre distance − 2R, body clearance to walls/obstacles)
// (the clearance is that of the body sphere, so both terms are 0 at contact and negative inside).
struct Margin {
  double value = 1e9;  // m; 1e9: nothing came within the runner's search radius
  double t = 0.0;      // end time of the step the minimum occurred in, s
  int a = -1, b = -1;  // agents: a pair (b ≥ 0) or agent a against a wall or obstacle (b = -1)
  std::string where;   // e.g. "pair cf1-cf3" or "cf2 / wall +x" or "cf1 / obstacle 0"
};

// The margin of a finished run from its summary (min(min_separation − 2R, min_clearance)).
double summary_margin(const Scenario& sc, const RunSummary& s);

// Runs sc for `duration` s (≤ 0: the scenario's) with the script and `inputs` applied (as `derg run
// SCENARIO --inputs FILE` does) and measures its margin. An error if the run fails.
Error evaluate_margin(const Scenario& sc, const std::vector<TargetCommand>& inputs, double duration, Margin& m);

struct FalsifyProgress {
  int evaluations = 0;       // candidate runs done
  double fraction = 0.0;     // of the budget (evaluations or seconds, whichever is nearer), 0..1
  double best_margin = 1e9;  // m
};

struct FalsifyOptions {
  int budget_evals = 200;       // candidate runs, ≥ 0; 0: no limit (budget_seconds must then be > 0)
  double budget_seconds = 0.0;  // wall time, s, ≥ 0; 0: no limit. Checked between generations (the first always runs)
  std::uint64_t seed = 1;       // seed of the search (not of the scenario's noise and loss)
  double duration = 0.0;        // simulated time of each candidate run, s, (0, scenario duration]; 0: the scenario's
  int threads = 0;              // OpenMP threads over candidates, ≥ 0; 0: the OpenMP default
  std::string dsm;              // "" keep the scenario's; else a governor::kDsmTypeNames entry
  std::string protocol;         // "" keep the scenario's; else a governor::kProtocolNames entry
  int governor = -1;            // -1 keep the scenario's; 0 direct mode; 1 governor on
  int batch = 8;                // candidates per generation, ≥ 1 (results depend on it, not on threads)
  int max_moves = 6;            // operator moves per candidate, [1, 100] (a swap adds two: one more is possible)
  // Also search the scenario's seed (its measurement-noise and message-loss realisation, within
  // the scenario's noise and channel settings); the result's seed is then needed for a replay.
  bool vary_seed = false;
  // Called after each generation (from the calling thread).
  std::function<void(const FalsifyProgress&)> progress;
};

struct FalsifyResult {
  int evaluations = 0;                // candidate runs of the search
  double wall_time = 0.0;             // s
  double duration = 0.0;              // simulated time of each candidate run, s
  Margin nominal;                     // the scenario with only the overrides (no operator moves)
  Margin search_best;                 // best margin found over `duration`
  Margin best;                        // the best candidate over the scenario's whole duration (what a replay reports)
  std::vector<TargetCommand> inputs;  // the worst case: governor overrides at t = 0, then the moves (sorted by t)
  std::uint64_t seed = 0;             // the scenario seed of the worst case (the scenario's unless vary_seed)
};

// No error when the options are valid for sc, else a message naming the option, its bound and
// value.
Error validate_falsify_options(const Scenario& sc, const FalsifyOptions& o);

// Searches for the inputs minimising the margin: random restarts plus a (1+λ) local search that
// perturbs times, durations and points of the incumbent's moves, with a step size adapted by
// success. Candidates of one generation are evaluated in parallel; generation and selection are
// sequential and seeded, so with an evaluation budget the result does not depend on the thread
// count. An error on invalid options or a failed run.
Error falsify(const Scenario& sc, const FalsifyOptions& o, FalsifyResult& out);

// Writes the result's inputs as an input file (header comments state the margin and where).
Error write_falsify_inputs(const std::string& path, const Scenario& sc, const FalsifyResult& r);

// A few lines: evaluations, margins (nominal, best), where and when.
std::string falsify_summary_text(const Scenario& sc, const FalsifyResult& r);

}  // namespace derg::scenario
