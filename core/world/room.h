// The confined room (an axis-aligned box) and its obstacles (vertical cylinders).
#pragma once

#include "core/common/types.h"

#include <array>
#include "core/common/error.h"

#include <string>
#include <vector>

namespace derg::world {

// A half-space constraint nᵀx + d ≥ 0 with unit normal n pointing into free space (m).
struct Plane {
  Vec3 n;    // unit normal into the room
  double d;  // offset, m: signed distance of x to the plane is nᵀx + d
};

struct Room {
  // Default: a small lab, 4 m × 4 m × 2.5 m, floor at z = 0, centred on the origin in x, y.
  Vec3 min{-2.0, -2.0, 0.0};  // m
  Vec3 max{2.0, 2.0, 2.5};    // m
  // The six bounding planes, in the order −x, +x, −y, +y, floor, ceiling (names below).
  std::array<Plane, 6> planes() const;
  static constexpr std::array<const char*, 6> kPlaneNames{"wall -x", "wall +x", "wall -y",
                                                          "wall +y", "floor",   "ceiling"};
  // Smallest signed distance from x to any of the six planes (negative outside), m.
  double clearance(const Vec3& x) const;
  Vec3 size() const { return max - min; }
  Vec3 centre() const { return 0.5 * (min + max); }
  // No error when the bounds are finite and each side is in [0.2, 10000] m.
  Error validate() const;
};

// An infinite vertical cylinder (floor to ceiling) of radius `radius` around (x, y).
struct Cylinder {
  double x = 0.0, y = 0.0;  // axis position, m
  double radius = 0.1;      // m, valid (0, room size)
  // Signed horizontal distance from the surface (negative inside), m.
  double clearance(const Vec3& p) const;
};

struct World {
  Room room;
  std::vector<Cylinder> cylinders;
  // Signed clearance of a sphere of radius r centred at p from every wall and cylinder, m;
  // with floor = false the floor plane is left out (a drone resting on it or taking off).
  double clearance(const Vec3& p, double r, bool floor = true) const;
};

}  // namespace derg::world
