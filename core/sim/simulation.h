// The swarm simulation: fixed-step loop decoupled from wall time, two-phase per step
// (docs/architecture.md "One step, as data"):
//   phase 1, agents in parallel, reading only the previous step's snapshot:
//       measured state (optionally noisy) + target + inbox -> governor -> applied reference v
//   exchange: each agent's message -> channel (range, delay, loss) -> neighbours' inboxes
//   phase 2, agents in parallel: controller(x, v) -> motor thrusts -> RK4 physics substeps
// Results are bit-identical for a given seed whatever the number of OpenMP threads.
#pragma once

#include "core/common/error.h"
#include "core/common/types.h"
#include "core/control/lee_controller.h"
#include "core/governor/governor.h"
#include "core/model/quadrotor.h"
#include "core/model/vehicle_params.h"
#include "core/sim/channel.h"
#include "core/sim/flight_modes.h"
#include "core/sim/movers.h"
#include "core/sim/neighbour_list.h"
#include "core/sim/snapshot.h"
#include "core/sim/step_record.h"
#include "core/world/neighbour_grid.h"
#include "core/world/room.h"

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace derg::sim {

// How the measurement error is drawn (docs/robustness.md §4).
//   Gaussian:    independent per axis, step and agent, 1σ = position_std / velocity_std;
//   Adversarial: at the bound, every step, in the direction that hurts most: the measured
//                position and velocity pushed away from the nearest hazard (room plane or other
//                drone), so the controller, tracking the measurement, carries the body towards it;
//   Bias:        at the bound, a slowly turning direction (period bias_period, phase per agent).
enum class NoiseMode : std::uint8_t { Gaussian, Adversarial, Bias };
inline constexpr std::array<const char*, 3> kNoiseModeNames{"gaussian", "adversarial", "bias"};
struct NoiseConfig {
  NoiseMode mode = NoiseMode::Gaussian;
  double position_std = 0.0;    // Gaussian: measurement noise on position, m (1σ, per axis); valid [0, 0.1]
  double velocity_std = 0.0;    // Gaussian: measurement noise on velocity, m/s (1σ, per axis); valid [0, 1]
  double position_bound = 0.0;  // Adversarial, Bias: ‖p̃ − p‖, m; valid [0, 0.1]
  double velocity_bound = 0.0;  // Adversarial, Bias: ‖ṽ − ṗ‖, m/s; valid [0, 1]
  double bias_period = 10.0;    // Bias: one turn of the direction, s; valid (0, 3600]
};

// When an agent counts as stalled (AgentRecord::stalled): governed and flying, its reference is
// farther than `away` from its (clamped) target and has not come `progress` closer to it for
// longer than `time`.
struct StallConfig {
  double time = 1.0;       // s; valid (0, 3600]
  double progress = 0.01;  // m; valid (0, 1]
  double away = 0.1;       // m; valid (0, 10]
};

struct AgentSetup {
  Vec3 p0 = Vec3::Zero();       // initial position, m
  double yaw0 = 0.0;            // initial yaw, rad
  bool landed = false;          // starts resting on the floor (p0.z is then ignored)
  std::string name;             // e.g. a crazyflies.yaml robot name
  model::VehicleParams params;  // per-agent vehicle parameters
  HandFlown hand_flown;         // flown by hand, outside the governor (docs/theory.md §15)
};

struct SimConfig {
  world::World world;                 // room and obstacles
  std::vector<AgentSetup> agents;     // one per drone
  control::LeeGains gains;            // primary controller gains (all agents)
  governor::GovernorConfig governor;  // governor settings (all agents)
  bool use_governor = true;           // false: direct mode, applied reference = target
  double agent_radius = 0.1;          // R_agent: collision radius, m (centres closer than 2R collide)
  double physics_rate = 1000.0;       // Hz, ≥ 1000, an integer multiple of control_rate
  double control_rate = 500.0;        // controller and governor rate, Hz (Ts = 1/rate)
  std::uint64_t seed = 1;             // seeds noise and channel loss
  NoiseConfig noise;
  ChannelConfig channel;  // the scenario loader copies its timeout into governor.neighbour_timeout
  StallConfig stall;      // stall diagnostic (AgentRecord::stalled)
  // Non-cooperative movers (docs/theory.md §15): people, and the reaction time T over which the
  // governed agents grow every mover (people and hand-flown drones) by its speed bound × T, s.
  std::vector<MoverSetup> movers;
  double mover_horizon = 0.5;  // s; valid [0, 10]
  // Benchmarks only: find neighbours with the naive O(N²) loop instead of the grid (same results).
  bool brute_force_neighbours = false;
  // Benchmarks and tests only: deliver every message within the interaction radius of the pair's
  // mean object extent instead of only those that can act in the receiver's next update (same
  // states; larger inboxes, and the diagnostics count the neighbours that cannot act too).
  bool deliver_all_in_radius = false;
  // No error when valid, else a message naming the fields and their values.
  Error validate() const;
  // First contact (docs/robustness.md): with a limited channel.range, a neighbour coming into
  // range must be heard before its message can act; returns a message naming channel.range, its
  // value and the least range (sim::least_range) when it is shorter, else no error. `m`
  // is the governor model built from this configuration. Scenario validation calls it; the
  // Simulation accepts shorter ranges (e.g. to study them).
  Error validate_first_contact(const governor::Model& m) const;
  // Starts the protocol cannot leave (docs/theory.md §6.4): with fixed spheres, agents whose
  // references start inside each other's δ_a layer; returns a message naming the pairs, their
  // spacing and the spacing needed, else no error. Scenario validation calls it; the
  // Simulation accepts such starts.
  Error validate_start() const;
};

class Simulation {
 public:
  // The simulation of cfg, or null with `err` naming the bad field when cfg is invalid
  // (SimConfig::validate()) or the governor model cannot be built from it ("governor: …").
  static std::unique_ptr<Simulation> create(SimConfig cfg, Error& err);
  // For a cfg known to be valid (validated, or built by code that keeps it valid): an invalid
  // one is a programming error, reported on stderr before std::abort() (docs/errors.md).
  explicit Simulation(SimConfig cfg);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Sets the operator target of one agent (m, world). Non-finite targets are rejected (false).
  bool set_target(int agent, const Vec3& r);
  // Advances one control period (1/control_rate s): governor, exchange, control, physics.
  void step();
  // Advances until time() ≥ t_end.
  void run_until(double t_end);
  // Restores the initial state (time 0, initial positions, targets at the initial positions).
  void reset();
  // Copies the state between two steps into `out` (reusing its buffers), and puts one back:
  // stepping on from a restored snapshot gives the same step records bit for bit as stepping on
  // from where it was taken (docs/history.md). restore() accepts only snapshots of a simulation
  // of the same configuration (agent count, channel delay); an error otherwise, the simulation
  // unchanged.
  void save(SimSnapshot& out) const;
  Error restore(const SimSnapshot& s);

  // Emergency stop of one agent: motor commands are zero from the next step on; the drone falls,
  // rests on the floor (landed) and stays Disarmed, whatever its target, until arm() or reset().
  bool emergency_stop(int agent);
  // Lands one agent under its applied reference: the governor brings the reference down to its
  // floor margin (agent, wall and obstacle constraints stay active), then the controller's
  // reference goes down to the floor at kTouchdownSpeed; at touch-down the motors stop
  // (Disarmed). The target is set to the landing point; later targets are ignored until arm().
  bool land(int agent);
  // Re-enables the motors of a Landing or Disarmed agent (no effect when Flying): the governor
  // restarts at the agent's position and the target is set there (the caller gives the take-off
  // target).
  bool arm(int agent);
  FlightMode mode(int agent) const { return modes_.mode(static_cast<std::size_t>(agent)); }
  // A person walks from where it is straight to (x, y) at its speed bound, leaving its path (a
  // GUI drag). False: no such mover or a non-finite goal.
  bool set_mover_goal(int mover, double x, double y);
  int num_movers() const { return static_cast<int>(cfg_.movers.size()); }
  // Takes agent `agent` out of the governor (on: flown by hand, docs/theory.md §15 "At run time")
  // or gives it back (off). On: its reference goes on from where it is, shaped to its
  // hand_flown bounds (the scenario's, or the defaults of HandFlown), it stops sending messages
  // and its neighbours see it as a mover from this step on. Off: its governor restarts at its
  // position (as after arm()). Either way the change is announced: every inbox is filled again
  // from the current messages, as at the start of a run. An error (nothing changes) for no such
  // agent, an agent that is not flying, or (on) one flying faster than its max_speed, which its
  // neighbours could not then bound.
  Error set_hand_flown(int agent, bool on);
  bool hand_flown(int agent) const { return hand_on_[static_cast<std::size_t>(agent)] != 0; }
  // Steps so far in which some mover went faster than its stated bound (summed over movers).
  std::uint64_t mover_bound_exceeded() const { return mover_exceeded_total_; }
  // Agent-steps so far in which a governed agent was cornered by a mover (StepRecord::movers_cornered).
  std::uint64_t mover_cornered() const { return mover_cornered_total_; }

  // Direct mode (off) or governed (on); switching on restarts each reference at its agent.
  void set_use_governor(bool on);
  // Replaces the governor configuration at run time (e.g. DSM type); on an error (the model
  // cannot be built from g) nothing changes. Agents' applied references are kept.
  Error set_governor_config(const governor::GovernorConfig& g);
  // Whether set_governor_config(g) would accept g (the same checks, nothing changed): a lookup
  // with nothing to say but yes or no (docs/errors.md rule 5).
  bool accepts_governor_config(const governor::GovernorConfig& g) const;

  double time() const { return static_cast<double>(step_count_) * dt_control_; }
  std::uint64_t step_count() const { return step_count_; }
  int num_agents() const { return static_cast<int>(states_.size()); }
  const SimConfig& config() const { return cfg_; }
  // The agents' shared governor model (e.g. for governor::phase_plane()).
  const governor::Model& governor_model() const { return *gov_model_; }
  const std::vector<model::QuadState>& states() const { return states_; }
  const std::vector<Vec3>& targets() const { return targets_; }
  const std::vector<governor::State>& governor_states() const { return gov_; }
  // Latest message received by `agent` from each neighbour (sorted by sender; with spheres only
  // from neighbours whose message can act in its next update), by pointer into the
  // simulation's message store: valid until the next step() / reset() / set_use_governor().
  std::span<const governor::Message* const> inbox_refs(int agent) const { return channel_.inbox(agent); }
  // The same messages as copies (built on demand, kept until the next step; not thread-safe).
  const std::vector<governor::Message>& inbox(int agent) const;
  // The record of the last completed step (empty before the first step).
  const StepRecord& record() const { return record_; }
  // Total violations (pairs or agents) recorded since the start.
  std::uint64_t violation_count() const { return violations_total_; }
  // How often the neighbour lists were rebuilt since construction (cost diagnostics).
  std::uint64_t neighbour_list_builds() const { return pos_list_.builds + channel_.neighbour_list_builds(); }

 private:
  // Direction of the measurement error of agent i in the Adversarial and Bias modes (unit).
  Vec3 error_direction(int i) const;
  Simulation(SimConfig cfg, governor::ModelPtr model);  // model: built from cfg, not null

  void phase_governor();
  void exchange();
  void phase_physics();
  void detect_violations(double t, bool final_substep);
  // The stall diagnostic of agent i at the end of the step (rec.gov holds its update).
  void update_stall(int i, AgentRecord& rec);
  void refresh_pairs(double t, bool record_violations);
  // Movers (docs/theory.md §15): where the people are at the start and end of this step, and
  // what the governors see of every mover; hand-flown drones' references; the step's checks.
  void advance_movers();
  void hand_flown_reference(int i, const Vec3& r);
  void mover_violations(double t, double frac);
  void mover_record();
  void silence_hand_flown();
  void rebuild_hand_index();  // hand_idx_ from hand_on_
  ChannelInput channel_input() const;
  SimConfig cfg_;
  double dt_control_ = 0.002, dt_physics_ = 0.001;
  int substeps_ = 2;
  std::uint64_t step_count_ = 0;
  std::shared_ptr<const governor::Model> gov_model_;  // shared with snapshots
  std::vector<model::QuadState> states_;
  std::vector<model::QuadState> measured_;
  std::vector<Vec3> targets_;
  std::vector<governor::State> gov_;
  std::vector<control::ControlOutput> ctrl_;
  std::vector<Vec3> ref_;  // the reference the controller tracked this step (the record's v)
  // The radio channel (channel.h); the simulation hands it each step's broadcasts and reads the
  // inboxes. When a reference or the governor configuration changes between steps (arm(),
  // set_governor_config()), the last delivery is made again before the next update.
  RadioChannel channel_;
  mutable std::vector<std::vector<governor::Message>> inbox_copy_;  // inbox(): copies on demand
  mutable std::vector<std::uint64_t> inbox_copy_at_;                // delivery they were made at (+1)
  bool redeliver_ = false;
  std::vector<Vec3> positions_;                  // scratch for the grid
  std::vector<char> pair_flag_;                  // agent is closer than 2R to another (this substep)
  double a_max_ = 0.0;                           // largest acceleration of any agent, 4 f_max / m + g, m/s²
  std::vector<std::pair<int, int>> candidates_;  // pairs that may come closer than 2R within a step
  std::vector<char>
      floor_cleared_;  // since it last landed the body has cleared the floor: 0 no, 1 yes (violations count it), 2 and its climb has ended (the clearance metric counts it too)
  FlightModes modes_;  // flight mode and landing state of each agent
  // Stall diagnostic: per agent the target last seen, the closest its reference has come to it
  // since, and when that closest approach was last improved by StallConfig::progress.
  std::vector<Vec3> stall_target_;
  std::vector<double> stall_best_, stall_since_;
  world::NeighbourGrid grid_;  // builds the neighbour list
  NeighbourList pos_list_;     // over positions: the step-end pair search
  StepRecord record_;
  std::uint64_t violations_total_ = 0;
  // Movers: people's positions at the start and end of the step (z = 0) and goals (NaN: on the
  // path); each hand-flown drone's reference velocity; what the governors read this step.
  std::vector<Vec3> mover_p0_, mover_p1_, mover_goal_;
  std::vector<Vec3> hand_vel_;
  std::vector<char> hand_on_;  // each agent flown by hand now (the scenario's flags, then set_hand_flown)
  std::vector<int> hand_idx_;  // the hand-flown agents, increasing
  std::vector<governor::Mover> mover_obs_;
  std::uint64_t mover_exceeded_total_ = 0;
  std::uint64_t mover_cornered_total_ = 0;
};

}  // namespace derg::sim
