// A loaded scenario: the simulation configuration plus everything a run needs around it
// (target script, duration, outputs). Plain data, built by the loader (loader.h); the headless
// runner (runner.h) and the GUI consume it. Format: docs/scenario-format.md. SI units.
#pragma once

#include "core/common/types.h"
#include "core/sim/simulation.h"

#include <cstdint>
#include <string>
#include <vector>

namespace derg::scenario {

// What a command does (docs/scenario-format.md "Input files"). Scripts hold targets only; a
// recorded session also holds the operator's other actions.
enum class CommandKind : std::uint8_t {
  Target,         // agent `agent` aims at r
  Governor,       // governor setting `setting` (inputs.h kGovernorSettings) becomes `value`, all agents
  Land,           // agent lands (sim::Simulation::land)
  EmergencyStop,  // agent's motors off (sim::Simulation::emergency_stop)
  Arm,            // agent's motors on again (sim::Simulation::arm), before a take-off target
  Script,         // the scenario's target script is applied (value 1) or not (value 0) from t on
  Mover,          // person `agent` (a movers: index) walks to (r.x, r.y) (sim::Simulation::set_mover_goal)
  Hand,           // agent flown by hand (value 1) or governed again (value 0) (sim::Simulation::set_hand_flown)
};

// One operator (or scripted) command: from time t on, agent `agent` aims at r (or the other
// kinds above). It is applied before the first control step whose start time is ≥ t
// (docs/scenario-format.md "When a command applies").
struct TargetCommand {
  double t = 0.0;                          // s from the start of the run, ≥ 0
  int agent = 0;                           // agent index, 0-based, in SimConfig::agents order (-1 for Governor)
  Vec3 r = Vec3::Zero();                   // target position in world, m (Target only)
  CommandKind kind = CommandKind::Target;  // what the command does
  int setting = -1;                        // Governor: index into kGovernorSettings
  double value = 0.0;  // Governor: new value (booleans 0/1, dsm/protocol by enum index), unit of the setting
};

// Logging and summary settings (`outputs:` section).
struct OutputSettings {
  double log_rate = 50.0;          // CSV rows per simulated second per agent, Hz; (0, control_rate]
  double settle_tolerance = 0.05;  // ‖p − r‖ within which an agent counts as settled, m; (0, 10]
  bool log_csv = true;             // write log.csv
};

// Take-off of agents that start landed (`takeoff:` section).
struct TakeoffSettings {
  double height = 0.5;  // height of the take-off target above the floor, m; inside the room
  double time = 0.0;    // time the take-off target is set, s; [0, duration]
};

struct Scenario {
  std::string name;         // `name:` or the file's stem
  std::string description;  // free text
  std::string source;       // file the scenario came from ("<embedded default>" etc.)
  int version = 1;          // format version
  sim::SimConfig sim;       // everything the Simulation needs
  double duration = 10.0;   // simulated time of a headless run, s; (0, 3600]
  // Target script: take-off targets and scripted waypoints/formations, sorted by t (stable: for
  // equal t the file order is kept, later commands win).
  std::vector<TargetCommand> script;
  OutputSettings outputs;
  TakeoffSettings takeoff;
};

// Hard limits checked before anything is allocated (so hostile files cannot exhaust memory).
inline constexpr int kMaxAgents = 10000;                    // agents per scenario
inline constexpr double kMaxDuration = 3600.0;              // s
inline constexpr int kMaxObstacles = 1000;                  // cylinders
inline constexpr int kMaxMovers = 1000;                     // people (movers:)
inline constexpr std::size_t kMaxScriptCommands = 2000000;  // target commands after expansion

}  // namespace derg::scenario
