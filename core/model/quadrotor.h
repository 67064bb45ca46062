// Rigid-body quadrotor dynamics with an X-configuration mixer (docs/theory.md §4.1).
//
//   ṗ = v;  m v̇ = −m g e₃ + T R e₃;  q̇ = ½ q ⊗ (0, ω);  J ω̇ = −ω × Jω + τ;  ḟ = (f_cmd − f)/τ_m
//   T  = f₁+f₂+f₃+f₄
//   τx = (l/√2)(−f₁ − f₂ + f₃ + f₄),  τy = (l/√2)(−f₁ + f₂ + f₃ − f₄),  τz = c_τ(−f₁ + f₂ − f₃ + f₄)
//
// Motor numbering as in the Crazyflie firmware's X layout: 1 front-right, 2 back-right,
// 3 back-left, 4 front-left (x forward, y left); 1 and 3 spin one way, 2 and 4 the other.
// The crazyflie and f450 types are quadrotors; the hexrotor type has its own allocation and
// integration (core/model/hexrotor.h), which rk4_step dispatches to.
#pragma once

#include "core/common/types.h"
#include "core/model/vehicle_params.h"

namespace derg::model {

// The state of any of derg's multirotors (quadrotor or hexrotor).
struct QuadState {
  Vec3 p = Vec3::Zero();      // position of the centre of mass in world, m
  Vec3 v = Vec3::Zero();      // velocity in world, m/s
  Quat q = Quat::Identity();  // attitude, body to world, order (w, x, y, z); kept unit
  Vec3 w = Vec3::Zero();      // body angular rates, rad/s
  Motors f = Motors::Zero();  // actual thrust of motors 1..n, N (equals the command when motor_tau = 0)
  bool landed = false;        // resting on the floor: held there until thrust exceeds weight
};

// Total thrust and body torques (T in N, τ in N m) from four motor thrusts.
struct Wrench {
  double thrust = 0.0;         // N, along body z
  Vec3 torque = Vec3::Zero();  // body frame, N m
};

// Quadrotor mixer (motors 1..4 of f).
Wrench mix(const VehicleParams& prm, const Motors& f);
// Inverse quadrotor mixer: motor thrusts realising (T, τ), each clamped to [f_min, f_max]
// (entries 5, 6 zero). Returns true when no motor had to be clamped.
bool unmix(const VehicleParams& prm, const Wrench& wr, Motors& f);

// Advances the state by dt with one classical RK4 step, motor commands held constant over the
// step (zero-order hold). The quaternion is renormalised after the step. floor_z is the height
// of the floor's surface (centre of mass of a landed drone is there): a drone below it with a
// net downward force is held landed. A hexrotor is integrated by hex_rk4_step.
void rk4_step(const VehicleParams& prm, const Motors& f_cmd, double dt, double floor_z, QuadState& s);

// The floor rules both integrators share. hold_landed: a landed vehicle whose thrust does not
// exceed its weight stays put, at rest, its motors following the command (with the lag).
// touch_down: a centre of mass below floor_z is put on the floor, at rest and level with its yaw
// kept, and counts as landed (no contact dynamics beyond that).
void hold_landed(const VehicleParams& prm, const Motors& f_cmd, double dt, QuadState& s);
void touch_down(double floor_z, QuadState& s);

}  // namespace derg::model
