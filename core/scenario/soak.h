// Soak: long flight of a scenario whose target script repeats (loop k flies the script shifted by
// k·duration) while random operator drags (seeded) pull targets through walls and neighbours.
// Checks the states stay finite, the attitude quaternions stay unit and the memory stays flat;
// `derg soak` and tests/scenario/test_soak.cpp run it (docs/scenario-format.md "Soak").
#pragma once

#include "core/common/error.h"
#include "core/scenario/scenario.h"

#include <cstdint>
#include <functional>
#include <string>

namespace derg::scenario {

struct SoakOptions {
  double duration = 3600.0;  // simulated time, s, (0, 1e6]
  std::uint64_t seed = 1;    // seed of the drags
  double drag_gap = 2.0;     // mean pause between the end of one drag and the next, s, > 0
  double check_rate = 10.0;  // state checks per simulated second, Hz, (0, control rate]
  double warmup = 30.0;      // simulated time after which the resident set size is first taken, s
  // Called with the fraction done (0..1), about 200 times per run.
  std::function<void(double)> progress;
};

struct SoakResult {
  double sim_time = 0.0;         // s
  double wall_time = 0.0;        // s
  std::uint64_t steps = 0;       // control steps
  std::uint64_t checks = 0;      // state checks (every agent each time)
  std::uint64_t nan_states = 0;  // agent states with a non-finite entry, over all checks
  double max_quat_error = 0.0;   // max |‖q‖ − 1| over all checks
  std::uint64_t violations = 0;  // violation events
  double min_margin = 1e9;       // min(pair distance − 2R, body clearance), m
  std::uint64_t drags = 0;       // operator drags flown
  std::uint64_t commands = 0;    // target commands applied (script and drags)
  int loops = 0;                 // times the script started
  std::uint64_t rss_warm = 0;    // resident set size after the warm-up, bytes (0: unknown)
  std::uint64_t rss_end = 0;     // at the end, bytes
  std::uint64_t rss_max = 0;     // largest after the warm-up, bytes
};

// Resident set size of this process, bytes (/proc/self/statm; 0 where unavailable).
std::uint64_t resident_set_bytes();

// Flies the soak; an error when the options are invalid or the simulation cannot be built.
Error run_soak(const Scenario& sc, const SoakOptions& o, SoakResult& out);

// A few lines: times, checks, NaN count, quaternion error, violations, margin, memory.
std::string soak_summary_text(const SoakResult& r);

}  // namespace derg::scenario
