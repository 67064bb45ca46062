// Primary (pre-stabilising) controller: Lee–Leok–McClamroch SE(3) geometric controller without
// integral term, as in the Crazyflie firmware's controller_lee.c (docs/theory.md §4.2).
//
//   F_d = g e₃ + K_p (v_ref − p) − K_d ṗ                 (acceleration, per unit mass, m/s²)
//   T   = m F_d · R e₃,      z_d = F_d / ‖F_d‖,  yaw ψ_d
//   e_R = ½ vee(R_dᵀ R − Rᵀ R_d),   e_ω = ω
//   τ   = −K_R e_R − K_ω e_ω + ω × Jω
//   motor thrusts = unmix(T, τ), saturated to [f_min, f_max]
//
// With a fast attitude loop the translational error e = p − v_ref follows ë = −k_p e − k_d ė,
// the model the governor assumes (docs/theory.md §3.2, §4.3).
#pragma once

#include "core/common/types.h"
#include "core/model/quadrotor.h"
#include "core/model/vehicle_params.h"

#include "core/common/error.h"

#include <string>

namespace derg::control {

struct LeeGains {
  // Position gains per unit mass (s^-2) and velocity gains per unit mass (s^-1).
  // Defaults 7 / 4 (a published Lee variant for the Crazyflie, docs/theory.md §4.2):
  // damping ratio 4 / (2√7) = 0.76. Valid kp in (0, 100], kd in (0, 50].
  double kp_xy = 7.0;
  double kp_z = 7.0;
  double kd_xy = 4.0;
  double kd_z = 4.0;
  // Attitude gains, N m/rad and N m s/rad, chosen for a roll/pitch natural frequency of about
  // 25 rad/s with damping 0.8 on the Crazyflie's inertia (ω_n² J, 2 ζ ω_n J), yaw about 12 rad/s:
  // about ten times faster than the translational loop, so ë ≈ −k_p e − k_d ė holds closely.
  Vec3 kR{0.0104, 0.0104, 0.0042};
  Vec3 kw{0.00066, 0.00066, 0.00056};
  double yaw = 0.0;  // desired yaw, rad
  // No error when all gains are in range, else a message naming the gains and their values.
  Error validate() const;
};

struct ControlOutput {
  Motors f_cmd = Motors::Zero();  // motor thrust commands after saturation, N (quadrotors: entries 1..4)
  double thrust = 0.0;            // total thrust before saturation, N
  bool saturated = false;         // some motor was clamped
  // What the inner loop asked of the motors beyond the thrust model (docs/robustness.md §5):
  double torque_share = 0.0;  // largest per-motor thrust the demanded torques need, |f_i − T/4| before clamping, N
  double axis_angle = 0.0;    // angle between the body z axis and the demanded force F_d, rad
  // Hexrotor only (docs/theory.md §16.2): the least distance of a rotor's command to its limits
  // before clamping, min_i min(f_max − f_i, f_i − f_min), N (negative: some rotor saturates).
  double rotor_slack = 0.0;
};

// One controller evaluation for a set-point v_ref (position, world, m) with zero feed-forward.
// The quadrotor's Lee controller; primary_control picks the vehicle type's own.
ControlOutput lee_control(const model::VehicleParams& prm, const LeeGains& g, const model::QuadState& s,
                          const Vec3& v_ref);

// The primary controller of prm's vehicle type: lee_control for the quadrotors, hex_control
// (core/control/hex_controller.h) for the hexrotor.
ControlOutput primary_control(const model::VehicleParams& prm, const LeeGains& g, const model::QuadState& s,
                              const Vec3& v_ref);

// The default gains of a vehicle type (docs/theory.md §4.2, §16.4): the position gains and the
// attitude gains that give the type's attitude loop its bandwidth on its inertia.
LeeGains default_gains(model::VehicleType t);

}  // namespace derg::control
