// Scenario loading and validation (format: docs/scenario-format.md). Every function reports the
// first problem through an Error (file:line:column, YAML path, what was expected) and never
// throws or exits. A scenario that loads is valid: SimConfig::validate(), the vehicle's and the
// controller's validate() and the governor model have been run on it.
#pragma once

#include "core/common/error.h"
#include "core/scenario/scenario.h"

#include <string>
#include <string_view>

namespace derg::scenario {

// Loads the scenario file at `path`. On failure returns a default Scenario and fills err.
Scenario load_scenario(const std::string& path, Error& err);

// Loads a scenario from YAML text. `name` is used as the file name in errors; relative paths
// inside (e.g. `crazyflies.file`) resolve against `base_dir` (current directory when empty).
Scenario load_scenario_from_string(std::string_view text, const std::string& name, Error& err,
                                   const std::string& base_dir = {});

// The default scenario embedded in the binary (assets/scenarios/default.yaml at build time).
std::string_view default_scenario_text();
// Loads the embedded default scenario (it always loads; err says why if it ever does not).
Scenario load_default_scenario(Error& err);

// Name used in errors and summaries for the embedded default.
inline constexpr const char* kDefaultScenarioName = "<embedded default.yaml>";

}  // namespace derg::scenario
