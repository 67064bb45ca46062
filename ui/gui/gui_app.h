// The interactive teleoperation app, independent of the window system: one call to frame()
// takes the frame's plain input events and the framebuffer size, runs teleop, steps the
// simulation with a fixed-step accumulator, draws the 3-D room through the shared renderer and
// the ImGui panels over it into the currently bound framebuffer. glfw_window.cpp runs it in a
// GLFW window; the tests run it in an EGL offscreen framebuffer (tests/gui/).
//
// The state the panels read and edit is explicit (ui_state.h): UiState persists across frames,
// FrameState holds this frame's window view and the panels' requests. A panel is a free function
// of (GuiApp's public operations, UiState, FrameState); no panel reaches GuiApp's private members.
//
// [SECTION] index (gui_app.cpp)
//   setup         init, scenarios, lessons, settings
//   input         ImGui IO from InputEvents, global keys, camera control, scripts
//   teleop        mouse drag, gamepad/keyboard intent, take off / land / stop, recording
//   stepping      fixed-step accumulator, pause / single step / speed, history for plots
//   drawing       scene + overlays, ImGui panels (panels.h, one per file), screenshot and video
#pragma once

#include "core/governor/governor_config.h"
#include "core/scenario/inputs.h"
#include "core/scenario/scenario.h"
#include "core/scenario/session.h"
#include "core/scene/camera.h"
#include "core/scene/draw_list.h"
#include "core/scene/scene_builder.h"
#include "core/sim/simulation.h"
#include "teleop/event_script.h"
#include "teleop/gamepad_mapping.h"
#include "teleop/input_events.h"
#include "teleop/mouse_teleop.h"
#include "teleop/mover_drag.h"
#include "ui/gui/camera_drag.h"
#include "ui/gui/dsm_compare.h"
#include "ui/gui/gui_settings.h"
#include "ui/gui/ui_state.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <deque>
#include <memory>
#include <set>
#include <string>
#include <vector>

struct ImGuiContext;
struct ImDrawData;

namespace derg::ui {
class GlRenderer;
class VideoPipe;
}  // namespace derg::ui

namespace derg::gui {

class Timeline;  // timeline.h

struct GuiOptions {
  std::string scenario;         // scenario file; empty: the embedded default
  std::string script;           // event script (teleop/event_script.h); empty: none
  std::string config_dir;       // settings + imgui.ini; empty: $XDG_CONFIG_HOME/derg or ~/.config/derg
  bool persist = true;          // read and write the settings and imgui.ini
  std::string gamepad_mapping;  // mapping file; empty: settings, else assets/gamepad.yaml, else built-in
  double ui_scale = 1.0;        // HiDPI content scale, [0.5, 4]
  int lesson = -1;              // open this lesson (0-based) instead of the scenario; −1: none
};

// What the window loop should do after a frame.
struct FrameResult {
  bool quit = false;  // the script or the user asked to quit
  int exit_code = 0;  // for quit
  bool idle = false;  // nothing changes without input (paused, no drag): may wait for events
};

// Rolling per-frame timing, ms.
struct FrameTimes {
  double frame_ms = 0.0;        // whole frame() call (CPU side, before buffer swap)
  double sim_ms = 0.0;          // simulation stepping
  double scene_ms = 0.0;        // scene building + 3-D render submission
  double scene_build_ms = 0.0;  // of which building the draw list
  double ui_ms = 0.0;           // ImGui build + render
  double ui_build_ms = 0.0;     // of which building the panels (the rest is ImGui's GL draw)
  double avg_frame_ms = 0.0;    // exponential average of frame_ms
};

class GuiApp {
 public:
  GuiApp();
  ~GuiApp();
  GuiApp(const GuiApp&) = delete;
  GuiApp& operator=(const GuiApp&) = delete;

  // Creates the ImGui context, the OpenGL3 ImGui backend and the 3-D renderer (a GL 3.3 context
  // must be current) and loads the scenario. false + message on error.
  Error init(const GuiOptions& opt);
  // One frame into the bound framebuffer (fb_w × fb_h px).
  FrameResult frame(const teleop::InputEvents& ev, int fb_w, int fb_h);
  // Saves settings and imgui.ini, stops any video, releases GL objects (context still current).
  void shutdown();

  // [SECTION] operations, also used by the tests and the menu
  Error open_scenario(const std::string& path);  // empty: embedded default
  Error open_lesson(int index);
  // Step k of the open lesson's suggested settings (Lesson::steps): applied through recorded
  // governor commands, then the run restarts at time 0. An error when there is no such step.
  Error apply_lesson_step(int k);
  Error save_scenario(const std::string& path) const;
  Error save_inputs(const std::string& path) const;
  void reset();
  void set_target(int agent, const Vec3& r);  // what teleop calls: sets and records
  // Applies one operator command now (its t is replaced by the sim time) and records it:
  // targets, governor settings, land, emergency stop, arm. false (+ notice) if refused.
  bool command(scenario::TargetCommand c);
  // Changes the governor (on/off and settings) through recorded commands, one per setting.
  void set_governor(const governor::GovernorConfig& g, bool on);
  // Switches the scenario's target script on or off, as a recorded command (`t,script,off`), so
  // that `derg run --inputs` gates the script the same way.
  void set_play_script(bool on);
  bool play_script() const { return session_->script_on(); }
  void take_off_all();
  void land_all();
  void emergency_stop();
  Error screenshot(const std::string& path);  // of the last drawn frame

  // [SECTION] state for tests and the window adapter
  sim::Simulation& simulation() { return session_->sim(); }
  const sim::Simulation& simulation() const { return session_->sim(); }
  const scenario::Scenario& scenario() const { return scenario_; }
  // The simulation drawn: while the timeline shows a past instant, a copy restored to it
  // (gui_timeline.cpp, docs/history.md), else the live one.
  const sim::Simulation& shown() const;
  // The timeline: the history of the session, the instant shown, resuming from it.
  Timeline& timeline() { return *timeline_; }
  const Timeline& timeline() const { return *timeline_; }
  // Scrubbing: shows the newest kept instant at or before time t, s (pauses; the present when t
  // is later), moves `entries` forward or back (Left/Right), or resumes the session from the
  // instant shown (false + notice if refused; true when not scrubbing). Operator commands given
  // while scrubbing resume first.
  void scrub_to(double t);
  void scrub_step(int entries);
  bool resume_from_shown();
  const std::vector<scenario::TargetCommand>& recorded_inputs() const { return session_->recorded(); }
  const std::vector<int>& selection() const { return ui_.selection; }
  void select(std::vector<int> agents);
  scene::Camera& camera() { return camera_; }
  Settings& settings() { return ui_.settings; }
  const FrameTimes& times() const { return times_; }
  bool paused() const { return paused_; }
  void set_paused(bool p) { paused_ = p; }
  double speed() const { return ui_.settings.speed; }
  double real_time_factor() const { return rtf_; }
  long frame_index() const { return frame_; }
  // ImGui's draw data of the last frame (valid until the next frame()).
  const ImDrawData* draw_data() const;
  // Pixel rectangle of a panel window drawn last frame (false if not drawn).
  bool panel_rect(const char* window_name, float& x, float& y, float& w, float& h) const;
  std::uint64_t violations_seen() const { return session_->violations(); }
  double min_separation_seen() const { return std::min(session_->min_separation(), ui_.plots.min_sep_sampled); }
  double min_clearance_seen() const { return session_->min_clearance(); }
  // The session's metrics so far, as `derg run` writes them to summary.json (settling, stalls).
  scenario::RunSummary run_summary() const { return session_->summary(); }
  const std::string& notice() const { return ui_.notice; }
  // The DSM comparison of lesson 4 (null otherwise): three simulations side by side.
  const DsmCompare* dsm_compare() const { return dsm_compare_.get(); }
  const teleop::GamepadMapping& gamepad_mapping() const { return operator_.mapping(); }

  // The persistent UI state the panels read and edit, and this frame's (ui_state.h).
  UiState& ui() { return ui_; }
  const UiState& ui() const { return ui_; }
  FrameState& frame_state() { return fs_; }

  // [SECTION] what the panels read and ask for (panels.h)
  bool estopped() const { return estop_; }  // emergency stop given, teleop locked
  void release_stop() { estop_ = false; }
  const teleop::Intent& intent() const { return intent_; }
  const teleop::MouseTeleop& mouse() const { return mouse_; }
  const teleop::MoverDrag& mover_drag() const { return mover_drag_; }
  int lesson() const { return lesson_; }  // open lesson, −1: none
  bool recording() const { return video_ != nullptr; }
  Error start_video(const std::string& path, int w, int h);
  void stop_video();
  void set_camera_preset(int which, int w, int h);
  void notify(std::string text, double seconds);  // the status bar's notice for `seconds` s
  // The DSM comparison's view textures (GL names, 0: none) and their size, px.
  unsigned view_texture(int k) const { return view_tex_[static_cast<std::size_t>(k)]; }
  int view_width() const { return view_w_; }
  int view_height() const { return view_h_; }

 private:
  // input
  void apply_script(teleop::InputEvents& ev, int w, int h);
  void global_keys(const teleop::InputEvents& ev);
  // teleop
  void teleop_frame(const teleop::InputEvents& ev, int w, int h);
  // timeline (gui_timeline.cpp)
  bool timeline_keys(const teleop::InputEvents& ev);  // true when it took Space or Right
  void timeline_reset();
  void shown_changed();  // the phase trail of the instant shown
  // stepping
  void step_sim(double wall_dt);
  void sample_history();
  void after_load();
  // drawing
  void build_scene(int w, int h);
  void render_scene(int w, int h);          // the 3-D view(s) into the bound framebuffer
  void end_compare();                       // leaves the DSM comparison, panels as before
  Error ensure_view_targets(int w, int h);  // the comparison's view textures
  void release_view_targets();
  void draw_panels(int w, int h);
  void write_video_frame(int w, int h);
  std::string config_path(const char* file) const;

  GuiOptions opt_;
  std::string ini_path_;
  ImGuiContext* imgui_ = nullptr;
  bool imgui_backend_ = false;
  std::unique_ptr<ui::GlRenderer> renderer_;

  scenario::Scenario scenario_;
  // The simulation with the scenario's script, its gate and the operator commands recorded
  // (session.h): the same unit `derg run --inputs` replays a recording with.
  std::unique_ptr<scenario::Session> session_;
  int lesson_ = -1;            // open lesson, −1: none
  std::string scenario_path_;  // where the scenario came from ("" embedded / lesson)

  scene::Camera camera_;
  bool camera_framed_ = false;
  scene::DrawList list_;
  scene::SceneBuilder builder_;  // scene options and trails
  CameraDrag camera_drag_;       // right/middle drag and wheel (camera_drag.h)

  teleop::MouseTeleop mouse_;
  teleop::MoverDrag mover_drag_;  // a person held by the mouse (docs/theory.md §15)
  teleop::OperatorInput operator_;
  teleop::Intent intent_;
  bool estop_ = false;                           // emergency stop given: motors off, teleop locked until released
  std::unique_ptr<DsmCompare> dsm_compare_;      // lesson 4: the copies with the other DSM types
  std::array<bool, 4> panels_before_compare_{};  // Controls, Safety, Plots, Phase shown before it
  scene::DrawList compare_list_;                 // scratch list of a copy's view
  // The comparison's views: each drawn into its own texture (GL names), shown by ImGui's
  // background draw list in its cell of the window (works with any window framebuffer, MSAA too).
  std::array<unsigned, DsmCompare::kViews> view_fbo_{}, view_tex_{}, view_depth_{};
  int view_w_ = 0, view_h_ = 0;  // size of each view texture, px

  std::unique_ptr<Timeline> timeline_;  // history ring and the instant shown (timeline.h)

  // stepping
  bool paused_ = false;
  double accum_ = 0.0;  // s of sim time owed to real time
  double rtf_ = 1.0;    // measured real-time factor
  double rtf_sim_ = 0.0, rtf_wall_ = 0.0;

  // script (test hook)
  teleop::EventScript script_;
  bool have_script_ = false;
  std::size_t script_pos_ = 0;
  teleop::InputEvents script_state_;
  std::set<int> held_keys_;  // keys the script holds down
  std::vector<std::string> pending_shots_;

  // capture
  std::unique_ptr<ui::VideoPipe> video_;  // recording (null: none)
  std::vector<unsigned char> pixels_;

  UiState ui_;     // what the panels read and edit (ui_state.h)
  FrameState fs_;  // this frame's window view and the panels' requests
  long frame_ = 0;
  FrameTimes times_;
  std::chrono::steady_clock::time_point last_frame_time_{};
};

}  // namespace derg::gui
