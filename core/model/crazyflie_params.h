// Crazyflie 2.1 physical parameters (docs/theory.md §9). A scenario may override any field.
#pragma once

#include "core/common/types.h"

#include "core/common/error.h"

#include <string>

namespace derg::model {

struct CrazyflieParams {
  double mass = 0.029;        // kg; CF2.1 firmware default (platform_defaults_cf2.h), valid (0, 1]
  double arm_length = 0.046;  // centre-to-motor distance, m (firmware, crazyswarm2), valid (0, 0.5]
  // Principal moments of inertia, kg m^2 (Förster ETHZ identification, off-diagonals dropped).
  Vec3 inertia{16.571710e-6, 16.655602e-6, 29.261652e-6};
  double f_min = 0.0;  // lowest thrust of one motor, N (motors do not reverse), valid [0, f_max)
  // Highest thrust of one motor, N. The Förster fit gives 0.160 N at full PWM; 0.15 N keeps a
  // margin for battery sag (thrust-to-weight 2.1 at 29 g). Valid (f_min, 1].
  double f_max = 0.15;
  double thrust_to_torque = 0.005964552;  // yaw torque per unit thrust, m (THRUST2TORQUE), valid (0, 0.1]
  // First-order motor lag time constant, s; 0 disables the lag (thrust follows the command
  // instantly). About 0.015-0.03 s on a real Crazyflie. Valid [0, 0.2].
  double motor_tau = 0.0;
  double body_radius = 0.07;  // prop-tip radius, m: used only for drawing; collisions use R_agent
  double gravity = kGravity;  // m/s^2

  double hover_thrust_per_motor() const { return mass * gravity / 4.0; }  // N
  // No error when all fields are in range, else a message naming the fields and their values.
  Error validate() const;
};

}  // namespace derg::model
