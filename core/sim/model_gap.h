// The model gap (docs/robustness.md §5): how far the full closed loop (Lee controller, rigid
// body, motor lag, saturation, 500 Hz sampling) strays from the linear translational model
// ë = −k_p e − k_d ė that every DSM certifies.
//
// measure_model_gap() flies one governed agent through a manoeuvre in the real simulation and
// compares, over windows of `horizon` seconds starting every `restart_every` seconds, the flown
// positions with the linear model started from the same state:
//   - moving: the linear model driven by the applied references the governor really issued
//     (held over each control step, as the controller holds them);
//   - frozen: both models with the reference frozen at the window's start (the certificate's own
//     assumption, §3.1 of docs/theory.md), the full loop simulated from a copy of the true state.
// The worst ‖p_full − p_linear‖ over all windows is the gap. The run also reports the inner
// loop's use of the torque reserve and its thrust-axis misalignment (the quantities the
// step-record diagnostics flag).
#pragma once

#include "core/common/types.h"
#include "core/sim/simulation.h"

#include <string>
#include <utility>
#include <vector>

namespace derg::sim {

// The thrust-axis misalignment the model-gap measurement covers, rad: the largest angle between
// body z and the demanded force over the envelope runs (docs/robustness.md §5) with a factor 1.25.
extern const double kThrustAxisAllowance;

// The step record's inner-loop flags (docs/robustness.md §5) from one controller output `u` of an
// agent with parameters `prm`, for a per-motor torque reserve Δf = `torque_reserve` (N): copies
// u.torque_share and u.axis_angle into `rec` and sets
//   torque_reserve_exceeded: the torques need more than Δf on some motor (the thrust interval
//                            [4(f_min + Δf), 4(f_max − Δf)] of docs/theory.md §4.4 assumes ≤ Δf);
//   thrust_axis_exceeded:    the body z axis is more than kThrustAxisAllowance off the demanded
//                            force, or the motors' thrust along that force is below 4(f_min + Δf).
// Only while flying: rec.landed and rec.motors_off must be set; both flags are false then.
// `t`: the step's end time, s (AgentRecord::inner_flag_t).
void flag_inner_loop(const control::ControlOutput& u, const model::VehicleParams& prm, double torque_reserve, double t,
                     AgentRecord& rec);

// A scripted manoeuvre for one agent: targets given at times (seconds from the start).
struct ModelGapManoeuvre {
  std::string name;
  Vec3 start = Vec3(0.0, 0.0, 1.25);             // initial (hover) position, m
  std::vector<std::pair<double, Vec3>> targets;  // (time, target), s and m
  double duration = 6.0;                         // flight time, s
};

struct ModelGapOptions {
  double horizon = 2.0;        // window length, s (the trajectory DSM's default horizon)
  double restart_every = 0.1;  // window spacing, s
  bool frozen = true;          // also the frozen-reference windows
  // With frozen windows and pred_dt > 0: also the trajectory DSM's prediction (controller and RK4
  // step pred_dt, zero-order hold, docs/theory.md §3.5) against the real loop, both frozen.
  double pred_dt = 0.0;  // s
};

struct ModelGapResult {
  double moving = 0.0;            // worst ‖p_full − p_linear‖, governor's references, m
  double frozen = 0.0;            // worst ‖p_full − p_linear‖, reference frozen at the window start, m
  double worst_at = 0.0;          // start of the window with the worst deviation (either kind), s
  double prediction = 0.0;        // worst ‖p_full − p_predicted‖ of the coarse-hold prediction (pred_dt), m
  double torque_share_max = 0.0;  // largest per-motor thrust the demanded torques needed, N
  double axis_angle_max = 0.0;    // largest angle between body z and the demanded force, rad
  double speed_max = 0.0;         // largest speed flown, m/s
  double ref_speed_max = 0.0;     // largest reference speed ‖v̇‖, m/s
  int torque_flags = 0;           // steps with AgentRecord::torque_reserve_exceeded
  int axis_flags = 0;             // steps with AgentRecord::thrust_axis_exceeded
  int saturated_steps = 0;        // steps with a motor command clamped
  std::uint64_t violations = 0;   // violations of the run (should be none)
  // Per window: its start, the scale s(x₀) of the error state at the start (governor::gap_scale),
  // and the window's worst frozen and moving gaps, m.
  struct Window {
    double t0 = 0.0, scale = 0.0, frozen = 0.0, moving = 0.0;
    // How far the full loop's frozen-reference positions leave the sets the DSM certifies for the
    // linear loop from the window's start (≤ frozen): along the worst of a set of directions n
    // beyond the wall rows' reach, beyond the own ball, and beyond the broadcast object (the
    // tube's capsule, or the sphere), m; ≤ 0 inside.
    double dir_excess = -1e9, ball_excess = -1e9, own_excess = -1e9;
  };
  std::vector<Window> windows;
  double gap() const { return frozen > moving ? frozen : moving; }
};

// Flies `m` with one agent of `cfg` (its first agent's parameters; the room, governor and gains
// of cfg) and measures the gap. cfg must be valid (Simulation's constructor precondition).
ModelGapResult measure_model_gap(const SimConfig& cfg, const ModelGapManoeuvre& m, const ModelGapOptions& o = {});

// The manoeuvres of the envelope in the default room (4 m × 4 m × 2.5 m around the origin):
// long jumps along x, z and a diagonal (the reference at its full speed κ·ρ_max), diagonal
// reversals at full speed, a fast zigzag of reversals, and short steps.
std::vector<ModelGapManoeuvre> envelope_manoeuvres();

}  // namespace derg::sim
