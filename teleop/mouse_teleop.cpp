#include "teleop/mouse_teleop.h"

#include <algorithm>
#include <cmath>

namespace derg::teleop {

// [SECTION] geometry

namespace {

// Smallest t ≥ 0 with ‖o + t d − c‖ = r, or a negative value when the ray misses.
double ray_sphere(const Vec3& o, const Vec3& d, const Vec3& c, double r) {
  const Vec3 oc = o - c;
  const double b = oc.dot(d);
  const double q = oc.squaredNorm() - r * r;
  const double disc = b * b - q;
  if (disc < 0.0) return -1.0;
  const double s = std::sqrt(disc);
  const double t0 = -b - s;
  if (t0 >= 0.0) return t0;
  const double t1 = -b + s;
  return t1 >= 0.0 ? 0.0 : -1.0;  // origin inside the sphere counts as a hit at 0
}

}  // namespace

PickHit pick(const Vec3& o, const Vec3& d, std::span<const Vec3> bodies, std::span<const Vec3> targets,
             double body_radius, double target_radius) {
  PickHit best;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const double t = ray_sphere(o, d, bodies[i], body_radius);
    if (t >= 0.0 && t < best.distance) best = {static_cast<int>(i), false, t};
  }
  PickHit tgt;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const double t = ray_sphere(o, d, targets[i], target_radius);
    if (t >= 0.0 && t < tgt.distance) tgt = {static_cast<int>(i), true, t};
  }
  // A target marker wins over a body just in front of it (at hover the marker sits inside its
  // own body, and the marker is what the operator aims at).
  if (tgt.agent >= 0 && tgt.distance <= best.distance + body_radius + target_radius) return tgt;
  return best;
}

bool ray_plane_z(const Vec3& o, const Vec3& d, double z0, double max_distance, Vec3& hit) {
  if (std::abs(d.z()) < 1e-4) return false;
  const double t = (z0 - o.z()) / d.z();
  if (t < 0.0 || t > max_distance) return false;
  hit = o + t * d;
  hit.z() = z0;
  return true;
}

bool ray_plane_vertical(const Vec3& o, const Vec3& d, const Vec3& anchor, const Vec3& view_dir, double max_distance,
                        Vec3& hit) {
  Vec3 n(view_dir.x(), view_dir.y(), 0.0);
  if (n.norm() < 1e-6) return false;  // looking straight down: no vertical plane faces us
  n.normalize();
  const double den = n.dot(d);
  if (std::abs(den) < 1e-4) return false;
  const double t = n.dot(anchor - o) / den;
  if (t < 0.0 || t > max_distance) return false;
  hit = o + t * d;
  return true;
}

// [SECTION] interaction

void MouseTeleop::box(double& x0, double& y0, double& x1, double& y1) const {
  x0 = std::min(px0_, px_);
  y0 = std::min(py0_, py_);
  x1 = std::max(px0_, px_);
  y1 = std::max(py0_, py_);
}

void MouseTeleop::start_drag(const View& view, const std::vector<int>& selection, const Vec3& o, const Vec3& d) {
  mode_ = Mode::Drag;
  drag_agents_ = selection;
  drag_start_.clear();
  for (int a : drag_agents_) drag_start_.push_back(view.targets[static_cast<std::size_t>(a)]);
  anchor0_ = view.targets[static_cast<std::size_t>(press_agent_)];
  offset_.setZero();
  // The grab point: the press ray on the target's horizontal plane, so the motion between the
  // press and the start of the drag is not lost.
  const double far = view.cam ? 4.0 * view.cam->distance + 50.0 : 50.0;
  have_hit_ = ray_plane_z(o, d, anchor0_.z(), far, last_hit_);
  vertical_ = false;
}

MouseTeleop::Output MouseTeleop::update(const InputEvents& ev, const View& view, std::vector<int>& selection) {
  Output out;
  const int n = static_cast<int>(view.bodies.size());
  const bool down = ev.mouse_down[kMouseLeft];
  const bool press = down && !was_down_;
  const bool release = !down && was_down_;
  was_down_ = down;
  px_ = ev.mouse_x;
  py_ = ev.mouse_y;

  // The ray under the cursor.
  Vec3 o = Vec3::Zero(), d = Vec3::UnitZ();
  const bool in_view =
      view.cam && ev.mouse_x >= 0 && ev.mouse_y >= 0 && ev.mouse_x < view.width && ev.mouse_y < view.height;
  if (in_view) view.cam->ray(ev.mouse_x, ev.mouse_y, view.width, view.height, o, d);
  const double far = view.cam ? 4.0 * view.cam->distance + 50.0 : 50.0;

  hover_ = -1;
  if (in_view && view.mouse_free && mode_ != Mode::Drag) {
    hover_ = pick(o, d, view.bodies, view.targets, view.body_radius, view.target_radius).agent;
  }

  auto set_selection = [&](std::vector<int> s) {
    std::sort(s.begin(), s.end());
    s.erase(std::unique(s.begin(), s.end()), s.end());
    if (s != selection) {
      selection = std::move(s);
      out.selection_changed = true;
    }
  };
  auto selected = [&](int a) { return std::binary_search(selection.begin(), selection.end(), a); };

  // Press: start a pick or a box.
  if (press && mode_ == Mode::Idle) {
    if (!view.mouse_free || !in_view) {
      was_down_ = true;  // a press that ImGui took: ignore until release
      return out;
    }
    px0_ = ev.mouse_x;
    py0_ = ev.mouse_y;
    press_o_ = o;
    press_d_ = d;
    press_shift_ = ev.shift;
    press_ctrl_ = ev.ctrl;
    const PickHit h = pick(o, d, view.bodies, view.targets, view.body_radius, view.target_radius);
    press_agent_ = h.agent;
    if (h.agent >= 0) {
      press_was_selected_ = selected(h.agent);
      // A plain press on an unselected drone selects it alone; with Shift/Ctrl it is added.
      if (!press_was_selected_) {
        std::vector<int> s = (press_shift_ || press_ctrl_) ? selection : std::vector<int>{};
        s.push_back(h.agent);
        set_selection(s);
      }
      mode_ = Mode::Press;
    } else {
      mode_ = Mode::Box;
      box_moved_ = false;
    }
  }

  const double moved = std::hypot(ev.mouse_x - px0_, ev.mouse_y - py0_);

  // Press held: becomes a drag once the cursor moved beyond the slop.
  if (mode_ == Mode::Press && down && moved > click_slop && press_agent_ >= 0 && press_agent_ < n) {
    start_drag(view, selection, press_o_, press_d_);
  }

  // Drag: move the group on a horizontal plane, or vertically with Shift; the wheel also lifts.
  if (mode_ == Mode::Drag && down) {
    const bool vertical = ev.shift;
    if (vertical != vertical_) {
      have_hit_ = false;
      // Entering altitude mode re-anchors at the current cursor on the vertical plane.
    }  // switching planes re-anchors without a jump
    vertical_ = vertical;
    const Vec3 anchor = anchor0_ + offset_;
    Vec3 hit;
    bool ok = false;
    if (in_view) {
      ok = vertical ? ray_plane_vertical(o, d, anchor, view.cam->target - view.cam->eye(), far, hit)
                    : ray_plane_z(o, d, anchor.z(), far, hit);
    }
    if (ok) {
      if (have_hit_) {
        Vec3 step = hit - last_hit_;
        if (vertical) step = Vec3(0.0, 0.0, step.z());
        else step.z() = 0.0;
        offset_ += step;
      }
      last_hit_ = hit;
      have_hit_ = true;
    }
    if (ev.wheel != 0.0 && view.mouse_free) {
      offset_.z() += wheel_step * ev.wheel;
      have_hit_ = false;
      out.wheel_used = true;
    }
    // Keep the whole group inside the bounds, preserving its shape.
    for (std::size_t k = 0; k < drag_agents_.size(); ++k) {
      const Vec3 p = drag_start_[k] + offset_;
      for (int c = 0; c < 3; ++c) {
        if (p[c] < view.bound_min[c]) offset_[c] += view.bound_min[c] - p[c];
        if (p[c] > view.bound_max[c]) offset_[c] -= p[c] - view.bound_max[c];
      }
    }
    for (std::size_t k = 0; k < drag_agents_.size(); ++k) {
      const int a = drag_agents_[k];
      if (a < 0 || a >= n) continue;
      const Vec3 r = drag_start_[k] + offset_;
      if ((r - view.targets[static_cast<std::size_t>(a)]).norm() > 1e-9) out.targets.emplace_back(a, r);
    }
  }

  // Box: track the rectangle.
  if (mode_ == Mode::Box && down && moved > click_slop) box_moved_ = true;

  if (release) {
    if (mode_ == Mode::Press) {
      // A click (no drag) with Shift/Ctrl on an already selected drone removes it.
      if ((press_shift_ || press_ctrl_) && press_was_selected_) {
        std::vector<int> s;
        for (int a : selection)
          if (a != press_agent_) s.push_back(a);
        set_selection(s);
      } else if (!press_shift_ && !press_ctrl_) {
        set_selection({press_agent_});
      }
    } else if (mode_ == Mode::Box) {
      if (box_moved_ && view.cam) {
        double x0, y0, x1, y1;
        box(x0, y0, x1, y1);
        std::vector<int> s = (press_shift_ || press_ctrl_) ? selection : std::vector<int>{};
        for (int a = 0; a < n; ++a) {
          scene::Vec2 px;
          if (view.cam->project(view.bodies[static_cast<std::size_t>(a)], view.width, view.height, px) &&
              px.x() >= x0 && px.x() <= x1 && px.y() >= y0 && px.y() <= y1)
            s.push_back(a);
        }
        set_selection(s);
      } else if (!press_shift_ && !press_ctrl_) {
        set_selection({});  // click on empty space clears the selection
      }
    }
    mode_ = Mode::Idle;
    box_moved_ = false;
    vertical_ = false;
    drag_agents_.clear();
    drag_start_.clear();
  }
  return out;
}

}  // namespace derg::teleop
