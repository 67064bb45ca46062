// Dragging a person with the mouse (docs/theory.md §15): press on a person's body, move the
// cursor, and the person walks toward where the cursor puts it at its speed bound (a
// `mover` command, so the drag is recorded and replays). Pure geometry on scene::Camera, like
// MouseTeleop; the GUI asks this first and hides the press from MouseTeleop while a person is
// held.
#pragma once

#include "core/common/types.h"
#include "core/scene/camera.h"
#include "teleop/input_events.h"

#include <optional>
#include <span>

namespace derg::teleop {

// A person's body as the GUI sees it: a vertical cylinder standing on the floor.
struct MoverBody {
  double x = 0.0, y = 0.0;  // centre on the floor, m
  double radius = 0.25;     // m
  double height = 1.8;      // top above the floor, m
};

// Distance along the ray (origin o, unit direction d) to the first point inside the cylinder of
// body b standing on the floor z = floor_z, or a negative value when the ray misses it.
double ray_mover(const Vec3& o, const Vec3& d, const MoverBody& b, double floor_z);

class MoverDrag {
 public:
  struct View {
    const scene::Camera* cam = nullptr;
    int width = 1, height = 1;  // framebuffer, px
    std::span<const MoverBody> bodies;
    double floor_z = 0.0;          // m
    double nearest_drone = 1e300;  // distance along the press ray to the nearest drone or target hit, m
    bool mouse_free = true;        // false when ImGui wants the mouse
  };
  struct Goal {
    int mover = -1;
    double x = 0.0, y = 0.0;  // m
  };

  // One frame. Returns a new goal while a person is held and the cursor moved it by more than
  // min_step (each one becomes a recorded command; the small steps of a slow drag are skipped).
  std::optional<Goal> update(const InputEvents& ev, const View& view);

  bool holding() const { return held_ >= 0; }  // a press on a person is being dragged: hide it from MouseTeleop
  int held() const { return held_; }           // the person held, −1: none
  int hover() const { return hover_; }         // the person under the cursor, −1: none
  Vec3 goal() const { return goal_; }          // the last goal given, on the floor, m

  double min_step = 0.02;  // m between two goals of one drag

 private:
  bool was_down_ = false;
  int held_ = -1;
  int hover_ = -1;
  Vec3 grab_offset_ = Vec3::Zero();  // body centre − the grabbed point, horizontally, m
  double grab_z_ = 0.0;              // height of the grabbed point, m
  Vec3 goal_ = Vec3::Zero();
  bool have_goal_ = false;
};

}  // namespace derg::teleop
