// Primary controller of the tilted hexrotor (docs/theory.md §16.2): PD+g on the position with
// feedback linearisation through the 6×6 allocation, the attitude held level at the desired yaw.
//
//   a_d = −K_p (p − v_ref) − K_d ṗ,   F_w = m (a_d + g e₃)         (world-frame force)
//   R_d = R_z(ψ_d),  e_R = ½ vee(R_dᵀ R − Rᵀ R_d),   τ = −K_R e_R − K_ω ω + ω × Jω
//   f = A⁻¹ [Rᵀ F_w; τ],  each rotor clamped to [f_min, f_max]
//
// While no rotor is clamped, R·(body force) = F_w exactly whatever the attitude, so
// p̈ = a_d and the translational error follows ë = −k_p e − k_d ė exactly: the linear model every
// DSM certifies. Saturation is the only departure, and the governor keeps the rotors inside
// their limits (the rotor rows of §16.2).
#pragma once

#include "core/control/lee_controller.h"

namespace derg::control {

ControlOutput hex_control(const model::VehicleParams& prm, const LeeGains& g, const model::QuadState& s,
                          const Vec3& v_ref);

}  // namespace derg::control
