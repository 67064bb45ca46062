// Fully actuated hexrotor with tilted propellers (docs/theory.md §16.1).
//
// Rotor i (i = 0..5) sits at angle γ_i = i·60° from the body x axis at distance l; its propeller
// is tilted by α_i = (−1)^i α about the arm, so it pushes along
//   d_i = (sin α_i sin γ_i, −sin α_i cos γ_i, cos α_i)
// and spins in the direction σ_i = (−1)^i, its drag torque −σ_i c_τ f_i d_i. The body wrench is
//   [F; τ] = A f,  A's column i = [d_i; r_i × d_i − σ_i c_τ d_i],  r_i = l (cos γ_i, sin γ_i, 0),
// and A is invertible for α ≠ 0: force and torque are commanded independently, so the vehicle
// holds its attitude level while it accelerates in any direction.
//
//   ṗ = v;  m v̇ = −m g e₃ + R F;  q̇ = ½ q ⊗ (0, ω);  J ω̇ = −ω × Jω + τ;  ḟ = (f_cmd − f)/τ_m
#pragma once

#include "core/common/types.h"
#include "core/model/vehicle_params.h"

#include <Eigen/Core>

namespace derg::model {

struct QuadState;

using Mat6 = Eigen::Matrix<double, 6, 6>;

struct HexAllocation {
  Mat6 A = Mat6::Zero();     // rotor thrusts → body [force; torque]
  Mat6 Ainv = Mat6::Zero();  // body [force; torque] → rotor thrusts
};

// The allocation of prm (arm_length, tilt, thrust_to_torque), cached per thread for the last
// parameter set asked for.
const HexAllocation& hex_allocation(const VehicleParams& prm);

// Rotor thrusts that hold the level hexrotor in hover: A⁻¹ [0, 0, m g, 0, 0, 0].
Motors hex_hover_motors(const VehicleParams& prm);

// Body force and torque of six rotor thrusts.
void hex_mix(const VehicleParams& prm, const Motors& f, Vec3& force, Vec3& torque);

// RK4 step of the hexrotor (the same integration, hold and floor rules as model::rk4_step).
void hex_rk4_step(const VehicleParams& prm, const Motors& f_cmd, double dt, double floor_z, QuadState& s);

}  // namespace derg::model
