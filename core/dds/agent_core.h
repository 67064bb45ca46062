// One agent of a distributed swarm (docs/dds.md "Agents"): that drone's governor, its delivery of
// the neighbours' broadcasts, its controller and its dynamics, stepped like one agent of
// sim::Simulation (docs/architecture.md "One step, as data"), without any transport:
//
//   governor_phase()   measured state (noise) + target + inbox -> governor -> this step's broadcast
//   exchange(all)      every agent's broadcast of the step -> the same delivery logic as the
//                      in-process channel (a sim::RadioChannel over all agents' broadcasts) -> inbox
//   physics_phase()    controller -> motor thrusts -> RK4 substeps, wall clearance, stall, record
//
// Given the same broadcasts, each of these computes what sim::Simulation computes for this agent,
// bit for bit (tests/dds/test_agent_core.cpp); the pair checks between agents (nearest
// neighbour, collisions) need every agent's substep positions and are the coordinator's
// (swarm_record.h).
#pragma once

#include "core/governor/governor.h"
#include "core/model/quadrotor.h"
#include "core/scenario/scenario.h"
#include "core/sim/channel.h"
#include "core/sim/flight_modes.h"
#include "core/sim/simulation.h"
#include "core/sim/step_record.h"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace derg::dds {

// What one agent broadcast at a step, as the others receive it: its governor state (reference
// and message) and, for the simulated radio's range and delivery filter, its true state.
struct Broadcast {
  governor::State gov;         // v and last_msg are read
  Vec3 true_p = Vec3::Zero();  // m
  Vec3 true_v = Vec3::Zero();  // m/s
};

// The commands an agent accepts over DDS: targets, land and emergency stop (scenario::CommandKind).
// Governor changes, arm and script gating change what every agent's delivery depends on at once
// and are not carried (docs/dds.md "Limits").
bool command_supported(scenario::CommandKind k);

class AgentCore {
 public:
  // Agent `id` of the swarm cfg. Throws std::invalid_argument when cfg is invalid or id is out
  // of range (messages as sim::Simulation's).
  AgentCore(const sim::SimConfig& cfg, int id);
  ~AgentCore();
  AgentCore(const AgentCore&) = delete;
  AgentCore& operator=(const AgentCore&) = delete;

  int id() const { return id_; }
  int num_agents() const { return n_; }
  // Start time of the next step, s (sim::Simulation::time()).
  double time() const { return static_cast<double>(step_) * dt_; }
  std::uint64_t step_count() const { return step_; }
  const sim::SimConfig& config() const { return cfg_; }
  const governor::Model& model() const { return *model_; }

  // Applies a command addressed to this agent before the next step (as scenario::apply_command
  // on a Simulation). False + error for another agent, a non-finite target or an unsupported kind.
  Error apply(const scenario::TargetCommand& c);

  // Phase 1 of a step: this agent's governor update; returns its broadcast of the step.
  Broadcast governor_phase();
  // Whether the step has an exchange (the governor is on).
  bool governed() const { return cfg_.use_governor; }
  // Every agent's broadcast of this step, indexed by sender (all n, this agent's included):
  // delivers the inbox for the next step's update. Call between the two phases when governed().
  void exchange(std::span<const Broadcast> all);
  // Phase 2: controller and dynamics; completes the step (record(), substeps()).
  void physics_phase();
  // Free-running (docs/dds.md "Free-running"): from now on the inbox is the given messages (the
  // newest heard from each neighbour, as the transport delivered them, their stamps saying their
  // age) instead of the lock-step delivery; exchange() is then not called. Kept until the next call.
  void set_inbox(std::span<const governor::Message> msgs);

  // The record of the last completed step; nearest and nearest_id are left unset (1e9, -1),
  // violation is this agent's wall flag only: the pair checks are the coordinator's.
  const sim::AgentRecord& record() const { return rec_; }
  // Positions at the end of each physics substep of the last step, m.
  const std::vector<Vec3>& substeps() const { return sub_p_; }
  // Substeps of the last step with the body outside the room or inside an obstacle.
  int wall_violations() const { return wall_violations_; }
  const model::QuadState& state() const { return x_; }
  std::span<const governor::Message* const> inbox() const { return current_inbox(); }

  // Every agent's broadcast at the start (before the first step), as sim::Simulation::reset()
  // makes them; the same for every agent, since it depends on the configuration only.
  static std::vector<Broadcast> initial_broadcasts(const sim::SimConfig& cfg, const governor::Model& m);

 private:
  sim::SimConfig cfg_;
  int id_ = 0, n_ = 0;
  double dt_ = 0.002, dt_physics_ = 0.001;
  int substeps_ = 2;
  std::uint64_t step_ = 0;
  governor::ModelPtr model_;
  model::QuadState x_, measured_;
  Vec3 target_ = Vec3::Zero();
  governor::State gov_;
  control::ControlOutput ctrl_;
  sim::FlightModes modes_;  // one entry: this agent
  int floor_cleared_ = 2;   // as sim::Simulation's floor_cleared_
  Vec3 stall_target_;
  double stall_best_ = 0.0, stall_since_ = 0.0;
  sim::RadioChannel channel_;  // the in-process delivery logic, run on the received broadcasts
  std::vector<governor::State> all_gov_;
  std::vector<model::QuadState> all_x_;
  sim::AgentRecord rec_;
  std::vector<Vec3> sub_p_;
  int wall_violations_ = 0;
  bool external_ = false;  // free-running: the inbox is ext_ (set_inbox)
  std::vector<governor::Message> ext_msgs_;
  std::vector<const governor::Message*> ext_;
  std::span<const governor::Message* const> current_inbox() const;
};

}  // namespace derg::dds
