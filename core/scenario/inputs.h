// Recording and replay of operator target commands (docs/scenario-format.md "Input files").
//
// File format (CSV, UTF-8, one command per line, '#' lines are comments):
//   # derg inputs v1
//   t_s,agent,x_m,y_m,z_m
//   0.5,0,1.25,-0.5,1
// t_s: time the command was given, s (≥ 0, non-decreasing); agent: 0-based index; x_m, y_m,
// z_m: target in world, m. Numbers are written in the shortest form that reads back to the same
// double, so a replay reproduces the run bit for bit. A command applies before the first
// control step whose start time is ≥ t_s (CommandQueue).
#pragma once

#include "core/scenario/load_error.h"
#include "core/scenario/scenario.h"

#include <cstdio>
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

  // Creates (truncates) the file and writes the header; false and `error` on failure.
  bool open(const std::string& path, std::string& error);
  bool is_open() const { return f_ != nullptr; }
  // Appends one command. Returns false (and keeps the file open) on a write error or a
  // non-finite value.
  bool record(const TargetCommand& c, std::string& error);
  bool record(double t, int agent, const Vec3& r, std::string& error) {
    return record(TargetCommand{t, agent, r}, error);
  }
  // Flushes and closes; false on a write error.
  bool close(std::string& error);
  std::size_t count() const { return count_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  std::size_t count_ = 0;
};

// One command as a line of the file (no newline).
std::string format_command(const TargetCommand& c);

// Reads an input file. `num_agents` bounds the agent column (≤ 0: not checked). On failure
// returns {} and fills err (file:line:column, column name).
std::vector<TargetCommand> read_inputs(const std::string& path, int num_agents, LoadError& err);
std::vector<TargetCommand> read_inputs_from_string(const std::string& text, const std::string& name,
                                                   int num_agents, LoadError& err);

// Applies time-ordered commands to a simulation: before each step, every pending command with
// t ≤ sim.time() (the step's start time) is applied in order. GUI and headless runner share it.
class CommandQueue {
 public:
  CommandQueue() = default;
  explicit CommandQueue(std::vector<TargetCommand> cmds);  // sorted stably by t here
  // Applies the due commands; each applied one is passed to `rec` if not null. Returns the
  // number applied.
  int apply_due(sim::Simulation& sim, InputRecorder* rec = nullptr);
  void rewind() { next_ = 0; }
  bool done() const { return next_ >= cmds_.size(); }
  const std::vector<TargetCommand>& commands() const { return cmds_; }

 private:
  std::vector<TargetCommand> cmds_;
  std::size_t next_ = 0;
};

}  // namespace derg::scenario
