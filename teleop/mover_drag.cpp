#include "teleop/mover_drag.h"

#include "teleop/mouse_teleop.h"

#include <cmath>

namespace derg::teleop {

double ray_mover(const Vec3& o, const Vec3& d, const MoverBody& b, double floor_z) {
  // The ray's parameter interval inside the infinite cylinder, then inside the slab of its height.
  const double z0 = floor_z, z1 = floor_z + b.height;
  double t0 = 0.0, t1 = 1e300;
  const double ox = o.x() - b.x, oy = o.y() - b.y;
  const double a = d.x() * d.x() + d.y() * d.y();
  const double c = ox * ox + oy * oy - b.radius * b.radius;
  if (a < 1e-12) {
    if (c > 0.0) return -1.0;  // vertical ray outside the circle
  } else {
    const double bb = ox * d.x() + oy * d.y();
    const double disc = bb * bb - a * c;
    if (disc < 0.0) return -1.0;
    const double s = std::sqrt(disc);
    t0 = std::max(t0, (-bb - s) / a);
    t1 = std::min(t1, (-bb + s) / a);
  }
  if (std::abs(d.z()) < 1e-12) {
    if (o.z() < z0 || o.z() > z1) return -1.0;
  } else {
    double s0 = (z0 - o.z()) / d.z(), s1 = (z1 - o.z()) / d.z();
    if (s0 > s1) std::swap(s0, s1);
    t0 = std::max(t0, s0);
    t1 = std::min(t1, s1);
  }
  return t0 <= t1 ? t0 : -1.0;
}

std::optional<MoverDrag::Goal> MoverDrag::update(const InputEvents& ev, const View& view) {
  const bool down = ev.mouse_down[kMouseLeft];
  const bool press = down && !was_down_;
  was_down_ = down;
  Vec3 o = Vec3::Zero(), d = Vec3::UnitZ();
  const bool in_view =
      view.cam && ev.mouse_x >= 0 && ev.mouse_y >= 0 && ev.mouse_x < view.width && ev.mouse_y < view.height;
  if (in_view) view.cam->ray(ev.mouse_x, ev.mouse_y, view.width, view.height, o, d);
  const double far = view.cam ? 4.0 * view.cam->distance + 50.0 : 50.0;

  auto nearest = [&]() {
    int best = -1;
    double bt = 1e300;
    for (std::size_t k = 0; k < view.bodies.size(); ++k) {
      const double t = ray_mover(o, d, view.bodies[k], view.floor_z);
      if (t >= 0.0 && t < bt) {
        bt = t;
        best = static_cast<int>(k);
      }
    }
    // A drone (or its target) in front of the person wins: it is what the operator aims at.
    return bt < view.nearest_drone ? best : -1;
  };

  hover_ = -1;
  if (!down) held_ = -1;
  if (held_ < 0 && in_view && view.mouse_free) hover_ = nearest();
  if (press && in_view && view.mouse_free && hover_ >= 0) {
    held_ = hover_;
    have_goal_ = false;
    // The grabbed point of the body then follows the cursor on its horizontal plane.
    const MoverBody& b = view.bodies[static_cast<std::size_t>(held_)];
    const Vec3 p = o + ray_mover(o, d, b, view.floor_z) * d;
    grab_z_ = p.z();
    grab_offset_ = Vec3(b.x - p.x(), b.y - p.y(), 0.0);
    return std::nullopt;
  }
  if (held_ < 0 || !in_view) return std::nullopt;
  Vec3 hit;
  if (!ray_plane_z(o, d, grab_z_, far, hit)) return std::nullopt;
  const Vec3 g(hit.x() + grab_offset_.x(), hit.y() + grab_offset_.y(), view.floor_z);
  if (have_goal_ && (g - goal_).norm() < min_step) return std::nullopt;
  goal_ = g;
  have_goal_ = true;
  return Goal{held_, g.x(), g.y()};
}

}  // namespace derg::teleop
