// Trajectory-based DSM: forward prediction of the full nonlinear closed loop with the applied
// reference frozen (docs/theory.md §3.5, §7 steps 1–3).
//
// The prediction runs the same Lee controller (control::lee_control, motor saturation included)
// and the same rigid-body model (model::rk4_step, landing included) as the simulation, with
// controller and integrator step pred_dt (zero-order hold). It keeps only running minima and the
// tube, so it is allocation-free and deterministic.
#pragma once

#include "core/common/types.h"
#include "core/control/lee_controller.h"
#include "core/governor/tube_geometry.h"
#include "core/model/quadrotor.h"
#include "core/model/vehicle_params.h"
#include "core/world/room.h"

#include <array>

namespace derg::governor {

struct PredictionSetup {
  const model::VehicleParams* prm = nullptr;
  const control::LeeGains* gains = nullptr;
  const world::World* world = nullptr;
  std::array<world::Plane, 6> planes{};  // room planes (world::Room::planes order)
  double agent_radius = 0.1;             // R_a, m
  double floor_clear = 0.0;  // the floor counts once the body is this far above floor + R_a (the position margin), m
  double dt = 0.01;          // prediction step, s
  int steps = 200;           // number of steps (horizon = steps·dt)
  double T_min = 0.0;        // total-thrust interval with torque reserve (§4.4), N
  double T_max = 0.6;        // N
  // Hexrotor (docs/theory.md §16.2): the thrust margin is each rotor's, min(f_max − f̂_i, f̂_i − f_min)
  // less rotor_margin, over rotor_half_span = ½(f_max − f_min), instead of the total thrust's.
  bool rotors = false;
  double rotor_margin = 0.0;     // N
  double rotor_half_span = 1.0;  // N
  // Early stop [I]: every check_every steps, if terminal(ctx, x̂, v) ≥ stop_margin the
  // predicted state is deep inside the terminal invariant set, which certifies the rest of the
  // horizon (§3.5 last paragraph), so the prediction ends there. terminal = nullptr: never.
  double (*terminal)(const void* ctx, const model::QuadState& x, const Vec3& v) = nullptr;
  const void* ctx = nullptr;
  int check_every = 5;
  double stop_margin = 0.5;
};

struct PredictionResult {
  double thrust_margin = 1e9;           // min_τ min(T_max − T̂, T̂ − T_min) / (½(T_max − T_min)), 1
  std::array<double, 6> plane_slack{};  // min_τ (n·p̂ + d − R_a) per room plane, m
  bool floor_ignored = false;           // the body never clears the floor within the horizon
  double obstacle_slack = 1e9;          // min_τ over cylinders of (‖p̂_xy − o‖ − R_o − R_a), m
  double ball_max = 0.0;                // max_τ ‖p̂ − v‖, m (sphere protocol own set)
  TubeBuilder tube;                     // tube around [v, p(0)] containing all p̂ (§7 step 3)
  model::QuadState terminal;            // x̂ at the end of the prediction (T, or the early stop)
  int steps_run = 0;                    // steps actually predicted
  std::array<Vec3, 32> pts{};           // subsampled p̂ for drawing
  int n_pts = 0;
};

// Predicts from x0 with v frozen. The floor's slack only counts from the first predicted sample
// whose body has cleared the floor (p̂_z ≥ floor + R_a): a landed or taking-off agent is not
// in violation of the floor (the same rule the simulation's violation detector uses).
void predict_closed_loop(const PredictionSetup& s, const model::QuadState& x0, const Vec3& v, PredictionResult& out);

}  // namespace derg::governor
