// `derg gui --dds`: the window as a viewer and teleop client of a DDS swarm (docs/dds.md "The
// GUI as a viewer"). Like GuiApp it is independent of the window system: frame() takes plain
// input events and draws into the bound framebuffer (the GLFW window or, in tests, an EGL
// offscreen framebuffer). It runs no simulation: what it draws is what the agents publish
// (dds::SwarmViewer), through the same scene builder and renderer as the GUI; a drag publishes
// the target on derg_target. Closing it leaves the swarm flying.
#pragma once

#include "core/dds/swarm_viewer.h"
#include "core/scenario/scenario.h"
#include "core/scene/camera.h"
#include "core/scene/draw_list.h"
#include "core/scene/scene_builder.h"
#include "teleop/input_events.h"
#include "teleop/mouse_teleop.h"
#include "ui/gui/gui_app.h"

#include <chrono>
#include <memory>
#include <string>
#include <vector>

struct ImGuiContext;

namespace derg::ui {
class GlRenderer;
}

namespace derg::gui {

struct ViewerAppOptions {
  std::string scenario;  // the swarm's scenario file (agent count, room, names); empty: the embedded default
  dds::ViewerOptions dds;
  double ui_scale = 1.0;  // HiDPI content scale, [0.5, 4]
};

class ViewerApp {
 public:
  ViewerApp();
  ~ViewerApp();
  ViewerApp(const ViewerApp&) = delete;
  ViewerApp& operator=(const ViewerApp&) = delete;

  // Loads the scenario, joins the DDS domain, creates ImGui's context, its OpenGL3 backend and
  // the 3-D renderer (a GL 3.3 context must be current).
  Error init(const ViewerAppOptions& opt);
  // One frame: takes the samples that arrived, mouse teleop (a dragged target is published),
  // camera, the scene and the panels into the bound framebuffer (fb_w × fb_h px).
  FrameResult frame(const teleop::InputEvents& ev, int fb_w, int fb_h);
  // Releases the GL objects (context still current). The swarm is not told anything.
  void shutdown();
  Error screenshot(const std::string& path);  // of the last drawn frame

  const dds::SwarmViewer& viewer() const { return *viewer_; }
  dds::SwarmViewer& viewer() { return *viewer_; }
  const scenario::Scenario& scenario() const { return scenario_; }
  scene::Camera& camera() { return camera_; }
  const scene::DrawList& draw_list() const { return list_; }
  std::vector<int>& selection() { return selection_; }
  const std::string& notice() const { return notice_; }
  // The status line the bottom bar shows (also for tests): domain, run, agents live and lost.
  std::string status_line() const;
  // Pixel rectangle of a panel window drawn last frame (false if not drawn).
  bool panel_rect(const char* window_name, float& x, float& y, float& w, float& h) const;

 private:
  void teleop_frame(const teleop::InputEvents& ev, int w, int h);
  void draw_panels(int w, int h);

  ViewerAppOptions opt_;
  scenario::Scenario scenario_;
  std::unique_ptr<dds::SwarmViewer> viewer_;
  ImGuiContext* imgui_ = nullptr;
  bool imgui_backend_ = false;
  std::unique_ptr<ui::GlRenderer> renderer_;
  scene::Camera camera_;
  bool camera_framed_ = false;
  scene::DrawList list_;
  scene::SceneBuilder builder_;
  std::uint64_t observed_step_ = 0;  // newest step given to the trails
  teleop::MouseTeleop mouse_;
  std::vector<int> selection_;
  // Targets this viewer sent, shown until the agent reports them (DDS takes a few ms).
  std::vector<Vec3> sent_;
  std::vector<char> pending_;
  CameraDrag camera_drag_;  // right/middle drag and wheel (camera_drag.h)
  std::string notice_;
  double notice_time_ = 0.0;
  int fb_w_ = 0, fb_h_ = 0;
  std::vector<unsigned char> pixels_;
};

}  // namespace derg::gui
