#include "core/model/vehicle_params.h"

#include "core/model/hexrotor.h"

#include <cmath>
#include <sstream>

namespace derg::model {

namespace {
// Appends "field: value outside [lo, hi]" when x is not finite or not in range.
void check(std::ostringstream& os, const char* field, double x, double lo, double hi, bool lo_open = false) {
  const bool ok = std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi;
  if (!ok) {
    if (os.tellp() > 0) os << "; ";
    os << field << " = " << x << " is outside " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
  }
}
}  // namespace

bool parse_vehicle_type(std::string_view s, VehicleType& out) {
  for (int i = 0; i < 3; ++i)
    if (s == kVehicleTypeNames[i]) {
      out = static_cast<VehicleType>(i);
      return true;
    }
  return false;
}

Motors VehicleParams::hover_motors() const {
  Motors f = Motors::Zero();
  if (type == VehicleType::Hexrotor) f = hex_hover_motors(*this);
  else f.head<4>().setConstant(hover_thrust_per_motor());
  return f;
}

Error VehicleParams::validate() const {
  std::ostringstream os;
  check(os, "mass", mass, 0.0, 20.0, true);
  check(os, "arm_length", arm_length, 0.0, 1.0, true);
  for (int i = 0; i < 3; ++i) check(os, "inertia", inertia[i], 0.0, 10.0, true);
  check(os, "f_min", f_min, 0.0, 100.0);
  check(os, "f_max", f_max, 0.0, 100.0, true);
  if (std::isfinite(f_min) && std::isfinite(f_max) && f_min >= f_max) {
    if (os.tellp() > 0) os << "; ";
    os << "f_min = " << f_min << " must be below f_max = " << f_max;
  }
  check(os, "thrust_to_torque", thrust_to_torque, 0.0, 0.2, true);
  check(os, "motor_tau", motor_tau, 0.0, 0.2);
  check(os, "body_radius", body_radius, 0.0, 2.0, true);
  check(os, "gravity", gravity, 0.0, 100.0, true);
  if (type == VehicleType::Hexrotor) {
    check(os, "tilt", tilt, 0.05, 0.8);
  } else if (!(std::isfinite(tilt) && tilt == 0.0)) {
    if (os.tellp() > 0) os << "; ";
    os << "tilt = " << tilt << " is for the hexrotor only (a " << kVehicleTypeNames[static_cast<int>(type)]
       << " has untilted propellers: leave it 0)";
  }
  if (os.tellp() > 0) return Error{os.str()};
  // The weight must be liftable within the motor limits.
  if (type == VehicleType::Hexrotor) {
    const Motors h = hex_hover_motors(*this);
    for (int i = 0; i < 6; ++i)
      if (!(h[i] > f_min && h[i] < f_max)) {
        os << "the hexrotor cannot hover within [f_min, f_max] = [" << f_min << ", " << f_max << "] N: rotor " << i + 1
           << " would need " << h[i] << " N";
        break;
      }
  } else if (4.0 * f_max <= mass * gravity) {
    os << "4 f_max = " << 4.0 * f_max << " N cannot lift the weight m g = " << mass * gravity << " N";
  }
  return Error{os.str()};
}

VehicleParams vehicle_preset(VehicleType t) {
  VehicleParams p;  // the Crazyflie 2.1 (§9)
  p.type = t;
  if (t == VehicleType::F450) {
    // §16.3: mass, arm, motor lag and the rotor speed range with the thrust and moment constants
    // of a public multirotor simulator's F450 model; inertia from a uniform disc-and-plate
    // estimate, checked against a measured 460 mm quadrotor.
    p.mass = 1.7;
    p.arm_length = 0.225;
    p.inertia = Vec3(0.023, 0.023, 0.043);
    p.f_min = 0.226;  // 1.2216e-7 N/rpm² × (1360 rpm)²
    p.f_max = 10.0;   // 1.2216e-7 N/rpm² × (9068 rpm)² = 10.05 N
    p.thrust_to_torque = 0.07;
    p.motor_tau = 0.03;
    p.body_radius = 0.35;
  } else if (t == VehicleType::Hexrotor) {
    // §16.3: the F450's propulsion on a hexagonal frame, propellers tilted by 0.35 rad (20°).
    p.mass = 2.0;
    p.arm_length = 0.25;
    p.inertia = Vec3(0.033, 0.033, 0.0625);
    p.f_min = 0.226;
    p.f_max = 8.0;
    p.thrust_to_torque = 0.07;
    p.motor_tau = 0.0;
    p.body_radius = 0.38;
    p.tilt = 0.35;
  }
  return p;
}

}  // namespace derg::model
