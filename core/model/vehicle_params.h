// Vehicle parameters: the Crazyflie 2.1 (docs/theory.md §9), an F450-class quadrotor and a
// fully actuated hexrotor with tilted propellers (docs/theory.md §16). A scenario picks a type
// with `vehicle.type` and may override any field.
#pragma once

#include "core/common/types.h"

#include "core/common/error.h"

#include <string>
#include <string_view>

namespace derg::model {

// The airframe: it fixes the motor layout, the mixer and the primary controller.
//   crazyflie, f450: X quadrotor, four motors, Lee SE(3) controller (docs/theory.md §4);
//   hexrotor: six propellers tilted alternately about their arms, a 6×6 allocation and a
//             feedback-linearising PD+g controller that holds the attitude level (§16.2).
enum class VehicleType { Crazyflie, F450, Hexrotor };
inline constexpr const char* kVehicleTypeNames[] = {"crazyflie", "f450", "hexrotor"};
// The type named s, or false when s names none.
bool parse_vehicle_type(std::string_view s, VehicleType& out);

struct VehicleParams {
  VehicleType type = VehicleType::Crazyflie;
  double mass = 0.029;        // kg; CF2.1 firmware default (platform_defaults_cf2.h), valid (0, 20]
  double arm_length = 0.046;  // centre-to-motor distance, m (firmware, crazyswarm2), valid (0, 1]
  // Principal moments of inertia, kg m^2 (Förster ETHZ identification, off-diagonals dropped).
  Vec3 inertia{16.571710e-6, 16.655602e-6, 29.261652e-6};
  double f_min = 0.0;  // lowest thrust of one motor, N (motors do not reverse), valid [0, f_max)
  // Highest thrust of one motor, N. The Förster fit gives 0.160 N at full PWM; 0.15 N keeps a
  // margin for battery sag (thrust-to-weight 2.1 at 29 g). Valid (f_min, 100].
  double f_max = 0.15;
  double thrust_to_torque = 0.005964552;  // yaw torque per unit thrust, m (THRUST2TORQUE), valid (0, 0.2]
  // First-order motor lag time constant, s; 0 disables the lag (thrust follows the command
  // instantly). About 0.015-0.03 s on a real Crazyflie. Valid [0, 0.2].
  double motor_tau = 0.0;
  double body_radius = 0.07;  // prop-tip radius, m: used only for drawing; collisions use R_agent
  double gravity = kGravity;  // m/s^2
  // Hexrotor only: tilt of each propeller about its arm, rad, alternating in sign from rotor to
  // rotor (§16.1). Valid [0.05, 0.8] for the hexrotor (the allocation is singular at 0).
  double tilt = 0.0;

  int motors() const { return type == VehicleType::Hexrotor ? 6 : 4; }
  double hover_thrust_per_motor() const { return mass * gravity / 4.0; }  // N (quadrotors)
  // Motor thrusts that hold the vehicle level in hover (quadrotors: mg/4 each; the hexrotor:
  // its allocation's solution for the weight).
  Motors hover_motors() const;
  // No error when all fields are in range, else a message naming the fields and their values.
  Error validate() const;
};

// The preset of a type, with the sources of its numbers in docs/theory.md §9 and §16.
VehicleParams vehicle_preset(VehicleType t);

}  // namespace derg::model
