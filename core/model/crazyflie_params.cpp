#include "core/model/crazyflie_params.h"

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

Error CrazyflieParams::validate() const {
  std::ostringstream os;
  check(os, "mass", mass, 0.0, 1.0, true);
  check(os, "arm_length", arm_length, 0.0, 0.5, true);
  for (int i = 0; i < 3; ++i) check(os, "inertia", inertia[i], 0.0, 1.0, true);
  check(os, "f_min", f_min, 0.0, 1.0);
  check(os, "f_max", f_max, 0.0, 1.0, true);
  if (std::isfinite(f_min) && std::isfinite(f_max) && f_min >= f_max) {
    if (os.tellp() > 0) os << "; ";
    os << "f_min = " << f_min << " must be below f_max = " << f_max;
  }
  if (std::isfinite(f_max) && std::isfinite(mass) && 4.0 * f_max <= mass * gravity) {
    if (os.tellp() > 0) os << "; ";
    os << "4 f_max = " << 4.0 * f_max << " N cannot lift the weight m g = " << mass * gravity << " N";
  }
  check(os, "thrust_to_torque", thrust_to_torque, 0.0, 0.1, true);
  check(os, "motor_tau", motor_tau, 0.0, 0.2);
  check(os, "body_radius", body_radius, 0.0, 1.0, true);
  check(os, "gravity", gravity, 0.0, 100.0, true);
  return Error{os.str()};
}

}  // namespace derg::model
