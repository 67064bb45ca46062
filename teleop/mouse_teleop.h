// Mouse teleoperation in the 3-D view: pick a drone or its target with a ray from the camera,
// drag the target on a horizontal plane at its altitude (Shift-drag or the wheel changes the
// altitude), box-select or Shift/Ctrl-click several and drag the group keeping its shape.
// Pure geometry on scene::Camera; the GUI feeds it events not captured by ImGui.
#pragma once

#include "core/common/types.h"
#include "core/scene/camera.h"
#include "teleop/input_events.h"

#include <span>
#include <utility>
#include <vector>

namespace derg::teleop {

struct PickHit {
  int agent = -1;           // picked agent, −1: nothing
  bool on_target = false;   // the target marker was hit (else the body)
  double distance = 1e300;  // along the ray, m
};

// Nearest sphere hit by the ray (origin o, unit direction d): bodies of radius body_radius at
// `bodies`, target markers of radius target_radius at `targets` (either span may be empty).
PickHit pick(const Vec3& o, const Vec3& d, std::span<const Vec3> bodies, std::span<const Vec3> targets,
             double body_radius, double target_radius);

// Intersection of the ray with the plane z = z0; false when the ray is (nearly) parallel,
// points away, or meets it farther than max_distance (m).
bool ray_plane_z(const Vec3& o, const Vec3& d, double z0, double max_distance, Vec3& hit);
// Intersection with the vertical plane through `anchor` whose normal is the camera's viewing
// direction projected on the floor (used for altitude changes).
bool ray_plane_vertical(const Vec3& o, const Vec3& d, const Vec3& anchor, const Vec3& view_dir, double max_distance,
                        Vec3& hit);

class MouseTeleop {
 public:
  struct View {
    const scene::Camera* cam = nullptr;  // current camera
    int width = 1, height = 1;           // framebuffer, px
    std::span<const Vec3> bodies;        // agent positions, m
    std::span<const Vec3> targets;       // agent targets, m
    double body_radius = 0.1;            // pick radius of a body, m
    double target_radius = 0.08;         // pick radius of a target marker, m
    Vec3 bound_min{-1e3, -1e3, -1e3};    // targets are kept inside this box (m), which may be
    Vec3 bound_max{1e3, 1e3, 1e3};       //   larger than the room: targets may go into walls
    bool mouse_free = true;              // false when ImGui wants the mouse
  };
  struct Output {
    std::vector<std::pair<int, Vec3>> targets;  // new targets (agent, r) this frame
    bool selection_changed = false;
    bool wheel_used = false;  // the wheel changed an altitude (not a zoom)
  };

  // One frame; `selection` is the set of selected agents (sorted, unique), updated in place.
  Output update(const InputEvents& ev, const View& view, std::vector<int>& selection);

  bool dragging() const { return mode_ == Mode::Drag; }
  bool box_selecting() const { return mode_ == Mode::Box && box_moved_; }
  // Box corners in px (valid while box_selecting()).
  void box(double& x0, double& y0, double& x1, double& y1) const;
  int hover() const { return hover_; }                     // agent under the cursor, −1: none
  bool altitude_mode() const { return vertical_; }         // the current drag changes altitude
  Vec3 drag_anchor() const { return anchor0_ + offset_; }  // where the grabbed target is, m

  double wheel_step = 0.1;  // altitude change per wheel notch while dragging, m; valid (0, 1]
  double click_slop = 4.0;  // px the mouse may move and still count as a click

 private:
  enum class Mode { Idle, Press, Drag, Box };
  void start_drag(const View& view, const std::vector<int>& selection, const Vec3& o, const Vec3& d);
  Mode mode_ = Mode::Idle;
  bool was_down_ = false;
  bool vertical_ = false;
  bool box_moved_ = false;
  bool press_shift_ = false, press_ctrl_ = false;
  bool press_was_selected_ = false;
  int press_agent_ = -1;
  int hover_ = -1;
  double px0_ = 0, py0_ = 0, px_ = 0, py_ = 0;
  Vec3 anchor0_ = Vec3::Zero();   // grabbed target at the start of the drag, m
  Vec3 offset_ = Vec3::Zero();    // accumulated displacement of the group, m
  Vec3 last_hit_ = Vec3::Zero();  // last plane hit in the current mode, m
  bool have_hit_ = false;
  Vec3 press_o_ = Vec3::Zero(), press_d_ = Vec3::UnitZ();  // ray of the press
  std::vector<int> drag_agents_;
  std::vector<Vec3> drag_start_;  // their targets at the start of the drag, m
};

}  // namespace derg::teleop
