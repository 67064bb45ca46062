// Recording and replay of operator commands (docs/scenario-format.md "Input files").
//
// File format (CSV, UTF-8, one command per line, '#' lines are comments):
//   # derg inputs v2
//   t_s,agent,x_m,y_m,z_m
//   0.5,0,1.25,-0.5,1            target: agent 0 aims at (1.25, -0.5, 1) m
//   1.002,governor,kappa,0.8     governor setting (a key of the scenario's governor: section)
//   1.5,governor,dsm,trajectory
//   2,governor,enabled,false
//   3.1,land,0                   land agent 0
//   3.2,emergency_stop,1         motors of agent 1 off
//   4,arm,1                      motors of agent 1 on again (a take-off target follows)
//   5,script,off                 the scenario's target script is not applied from here on (on: again)
//   6,mover,0,1.5,-0.2           person 0 walks to (1.5, -0.2) m
//   7,hand,2,on                  agent 2 flown by hand from here on (off: governed again)
// t_s: time the command was given, s (≥ 0, non-decreasing); agent: 0-based index; x_m, y_m,
// z_m: target in world, m. Numbers are written in the shortest form that reads back to the same
// double, so a replay reproduces the run bit for bit. A command applies before the first
// control step whose start time is ≥ t_s (CommandQueue). Files of version 1 (targets only) read
// unchanged.
#pragma once

#include "core/common/error.h"
#include "core/governor/governor_settings.h"
#include "core/scenario/scenario.h"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

namespace derg::sim {
class Simulation;
}

namespace derg::scenario {

// Writes commands incrementally (each line flushed), so a crash loses at most the last command.
class InputRecorder {
 public:
  InputRecorder() = default;
  ~InputRecorder();
  InputRecorder(const InputRecorder&) = delete;
  InputRecorder& operator=(const InputRecorder&) = delete;

  // Creates (truncates) the file and writes the header.
  Error open(const std::string& path);
  bool is_open() const { return f_ != nullptr; }
  // Appends one command. An error (the file stays open) on a write error or a non-finite value.
  Error record(const TargetCommand& c);
  Error record(double t, int agent, const Vec3& r) { return record(TargetCommand{t, agent, r}); }
  // Flushes and closes; an error on a write error.
  Error close();
  std::size_t count() const { return count_; }
  // Drops the lines after the first `count` commands (the file is cut there, later commands
  // append after them): a session resumed from the past forgets the commands it gave after that
  // instant (docs/history.md). An error when count > count() or the file cannot be cut.
  [[nodiscard]] Error truncate(std::size_t count);

 private:
  std::FILE* f_ = nullptr;
  std::vector<long> ends_;  // file offset after the header and after each command
  std::string path_;
  std::size_t count_ = 0;
};

// Governor settings a command may change: the keys of the scenario's `governor:` section, in
// the order of their descriptors (core/governor/governor_settings.h); TargetCommand::setting is
// an index into it. "enabled" and "agent_xy_only" are booleans (value 0/1), "dsm" and
// "protocol" enums (value = index into governor::kDsmTypeNames / kProtocolNames), the others
// numbers in their unit.
inline constexpr const auto& kGovernorSettings = governor::kSettingNames;
inline constexpr int kGovernorSettingCount = static_cast<int>(governor::kSettingCount);
// Index of a setting name, -1 when unknown.
int governor_setting_index(const std::string& name);
// Current value of a setting in a configuration (same encoding as TargetCommand::value).
double governor_setting_value(const sim::SimConfig& cfg, int setting);
// A Governor command that sets `setting` to `value` at time t.
TargetCommand governor_command(double t, int setting, double value);
// A Land, EmergencyStop or Arm command for `agent` at time t.
TargetCommand agent_command(double t, CommandKind kind, int agent);
// A Script command: the scenario's target script on or off from time t.
TargetCommand script_command(double t, bool on);
// A hand-flight switch: agent `agent` flown by hand (on) or governed again (off).
TargetCommand hand_command(double t, int agent, bool on);
// The input file's word for a kind ("governor", "land", ... "hand"; "" for Target).
const char* command_kind_word(CommandKind k);
// The Governor commands that turn `from` into `to`, one per differing setting, in table order.
std::vector<TargetCommand> governor_changes(double t, const sim::SimConfig& from, bool from_on,
                                            const governor::GovernorConfig& to, bool to_on);

// Applies one command to a simulation now (whatever its t). An error when the simulation
// refuses it (unknown agent, non-finite target, invalid governor setting).
Error apply_command(sim::Simulation& sim, const TargetCommand& c);

// One command as a line of the file (no newline).
std::string format_command(const TargetCommand& c);

// Reads an input file. `num_agents` bounds the agent column (≤ 0: not checked). On failure
// returns {} and fills err (file:line:column, column name).
std::vector<TargetCommand> read_inputs(const std::string& path, int num_agents, Error& err);
std::vector<TargetCommand> read_inputs_from_string(const std::string& text, const std::string& name, int num_agents,
                                                   Error& err);

// Applies time-ordered commands to a simulation: before each step, every pending command with
// t ≤ sim.time() (the step's start time) is applied in order (apply_command). Session
// (session.h) holds one for the script and one for recorded inputs.
class CommandQueue {
 public:
  CommandQueue() = default;
  explicit CommandQueue(std::vector<TargetCommand> cmds);  // sorted stably by t here
  // Applies the due commands; each applied one is passed to `rec` if not null. Returns the
  // number applied.
  // `after`, if set, is called after each applied command (Session reacts to Script ones).
  int apply_due(sim::Simulation& sim, InputRecorder* rec = nullptr,
                const std::function<void(const TargetCommand&)>& after = {});
  void rewind() { next_ = 0; }
  // Index of the next command to apply, and setting it (a session snapshot's restore).
  std::size_t position() const { return next_; }
  void seek(std::size_t next) { next_ = std::min(next, cmds_.size()); }
  bool done() const { return next_ >= cmds_.size(); }
  const std::vector<TargetCommand>& commands() const { return cmds_; }

 private:
  std::vector<TargetCommand> cmds_;
  std::size_t next_ = 0;
};

}  // namespace derg::scenario
