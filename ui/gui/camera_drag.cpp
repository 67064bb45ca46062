// Mouse camera control (camera_drag.h).
#include "ui/gui/camera_drag.h"

#include <algorithm>
#include <cmath>

namespace derg::gui {

void CameraDrag::update(scene::Camera& cam, const teleop::InputEvents& ev, bool free, bool wheel_used, int h) {
  const double dx = last_mx >= 0 ? ev.mouse_x - last_mx : 0.0;
  const double dy = last_my >= 0 ? ev.mouse_y - last_my : 0.0;
  const bool right = ev.mouse_down[teleop::kMouseRight];
  const bool middle = ev.mouse_down[teleop::kMouseMiddle];
  if (!right) orbiting = false;
  if (!middle && !right) panning = false;
  if (free && right && !orbiting && !panning) (ev.shift ? panning : orbiting) = true;
  if (free && middle && !panning) panning = true;
  if (orbiting) {
    cam.yaw -= 0.006 * dx;
    cam.pitch = std::clamp(cam.pitch + 0.006 * dy, -1.55, 1.55);
  } else if (panning) {
    // Pan in the view plane, scaled so the point under the cursor follows it.
    const Vec3 fwd = (cam.target - cam.eye()).normalized();
    Vec3 rgt = fwd.cross(Vec3::UnitZ());
    if (rgt.norm() < 1e-6) rgt = Vec3(std::sin(cam.yaw), -std::cos(cam.yaw), 0.0);
    rgt.normalize();
    const Vec3 up = rgt.cross(fwd).normalized();
    const double k = 2.0 * cam.distance * std::tan(0.5 * cam.fov_y) / std::max(1, h);
    cam.target += k * (-dx * rgt + dy * up);
  }
  if (free && !wheel_used && ev.wheel != 0.0)
    cam.distance = std::clamp(cam.distance * std::pow(0.88, ev.wheel), 0.3, 150.0);
  last_mx = ev.mouse_x;
  last_my = ev.mouse_y;
}

}  // namespace derg::gui
