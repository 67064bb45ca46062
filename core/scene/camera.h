// An orbit camera (target, yaw, pitch, distance) with perspective projection; pure maths, shared
// by the renderer, picking in the GUI and pixel assertions in the image tests.
#pragma once

#include "core/common/types.h"

namespace derg::scene {

using Mat4 = Eigen::Matrix4d;
using Vec2 = Eigen::Vector2d;

struct Camera {
  Vec3 target{0.0, 0.0, 1.0};           // point looked at, m
  double yaw = -0.6;                    // rad, about world z, 0 looks along +x
  double pitch = 0.55;                  // rad, elevation above the horizontal, (−π/2, π/2)
  double distance = 7.0;                // m from target, > 0
  double fov_y = 0.9;                   // vertical field of view, rad
  double z_near = 0.02, z_far = 200.0;  // m

  Vec3 eye() const;
  Mat4 view() const;               // world -> camera (OpenGL convention)
  Mat4 proj(double aspect) const;  // camera -> clip
  // Pixel (x right, y down from the top-left) of a world point for a w×h image; false if behind.
  bool project(const Vec3& x, int w, int h, Vec2& px) const;
  // Ray through pixel (x, y): origin and unit direction in world.
  void ray(double px, double py, int w, int h, Vec3& origin, Vec3& dir) const;

  static Camera top(const Vec3& centre, double extent);    // looking down −z
  static Camera front(const Vec3& centre, double extent);  // looking along +y
  static Camera side(const Vec3& centre, double extent);   // looking along −x
  // Camera at (yaw, pitch) aimed at the centre of the box [lo, hi], as close as possible with
  // every corner inside the image of aspect w/h, keeping `margin` (fraction of the half-size,
  // [0, 0.9]) free at the border. The default view of the room.
  static Camera framing(const Vec3& lo, const Vec3& hi, double aspect, double yaw = -0.6, double pitch = 0.55,
                        double margin = 0.06);
};

}  // namespace derg::scene
