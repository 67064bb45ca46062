// The coordinator's side of a distributed run (docs/dds.md "Coordinator"): from every agent's
// part of a step (its record and its positions at the physics substeps, agent_core.h) the step's
// sim::StepRecord as sim::Simulation makes it (the nearest neighbour and the pair collisions, which
// need all agents), and the run's metrics as scenario::Session keeps them (summary.json).
#pragma once

#include "core/scenario/scenario.h"
#include "core/scenario/session.h"
#include "core/sim/step_record.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace derg::dds {

// One agent's part of a step.
struct AgentPart {
  sim::AgentRecord rec;     // nearest/nearest_id unset; violation: the agent's wall flag
  std::vector<Vec3> sub;    // position at the end of each physics substep, m
  int wall_violations = 0;  // substeps outside the room or inside an obstacle
};

class SwarmRecord {
 public:
  explicit SwarmRecord(const scenario::Scenario& sc);
  // Completes step k from the agents' parts (indexed by agent, all present); step_seconds is the
  // wall time the step took (summary timing). Returns the record (valid until the next call).
  const sim::StepRecord& step(std::uint64_t k, std::vector<AgentPart>& parts, double step_seconds);
  const sim::StepRecord& record() const { return record_; }
  void count_command() { metrics_.count_commands(1); }
  // The run's summary so far (as scenario::Session::summary(); scenario, source, wall_time,
  // real_time_factor and log_rows are the caller's).
  scenario::RunSummary summary() const;

 private:
  void refresh_pairs(double t, bool record_violations);

  int n_ = 0, substeps_ = 2;
  double dt_ = 0.002, dt_physics_ = 0.001, R_ = 0.1, a_max_ = 0.0, rate_ = 500.0;
  std::uint64_t steps_done_ = 0;
  std::vector<Vec3> pos_, vel_;
  std::vector<std::pair<int, int>> candidates_;
  sim::StepRecord record_;
  scenario::RunMetrics metrics_;  // as scenario::Session keeps them
};

}  // namespace derg::dds
