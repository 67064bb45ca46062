// Basic types shared by all of derg. SI units everywhere (m, s, kg, N, rad).
// World frame: right-handed, z up, x/y fixed by the room.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace derg {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
// Thrusts of a vehicle's motors, N: a quadrotor uses the first four entries (the rest stay zero),
// the tilted hexrotor all six (docs/theory.md §16).
inline constexpr int kMaxMotors = 6;
using Motors = Eigen::Matrix<double, kMaxMotors, 1>;
// Unit quaternion. Eigen's constructor takes (w, x, y, z); coeffs() returns (x, y, z, w).
// Every field of this type rotates body-frame vectors into the world frame.
using Quat = Eigen::Quaterniond;

inline constexpr double kGravity = 9.81;  // standard gravity used throughout, m/s^2

}  // namespace derg
