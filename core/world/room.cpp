#include "core/world/room.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace derg::world {

std::array<Plane, 6> Room::planes() const {
  return {Plane{Vec3(1, 0, 0), -min.x()}, Plane{Vec3(-1, 0, 0), max.x()}, Plane{Vec3(0, 1, 0), -min.y()},
          Plane{Vec3(0, -1, 0), max.y()}, Plane{Vec3(0, 0, 1), -min.z()}, Plane{Vec3(0, 0, -1), max.z()}};
}

double Room::clearance(const Vec3& x) const {
  const Vec3 lo = x - min, hi = max - x;
  return std::min(lo.minCoeff(), hi.minCoeff());
}

Error Room::validate() const {
  std::ostringstream os;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(min[i]) || !std::isfinite(max[i])) {
      os << "room bounds must be finite";
      return Error{os.str()};
    }
    if (!(max[i] - min[i] >= 0.2) || max[i] - min[i] > 1e4) {
      os << "room size along "
         << "xyz"[i] << " = " << max[i] - min[i] << " m is outside [0.2, 10000]";
      return Error{os.str()};
    }
  }
  return {};
}

double Cylinder::clearance(const Vec3& p) const { return std::hypot(p.x() - x, p.y() - y) - radius; }

double World::clearance(const Vec3& p, double r, bool floor) const {
  double c = room.clearance(p) - r;
  if (!floor) {
    const Vec3 lo = p - room.min, hi = room.max - p;
    c = std::min({lo.x(), lo.y(), hi.x(), hi.y(), hi.z()}) - r;
  }
  for (const Cylinder& cyl : cylinders) c = std::min(c, cyl.clearance(p) - r);
  return c;
}

}  // namespace derg::world
