// Persistent GUI settings (layers, panels, speed, camera, last files), stored as YAML in
// $XDG_CONFIG_HOME/derg/gui.yaml (or ~/.config/derg/gui.yaml); the window layout itself is in
// imgui.ini beside it.
#pragma once

#include "core/common/error.h"
#include "core/scene/scene_builder.h"

#include <string>

namespace derg::gui {

// The GUI's default layers: the scene builder's, with the navigation field on and the HUD off
// (the ImGui panels show the same numbers).
inline scene::Layers gui_default_layers() {
  scene::Layers l;
  l.nav_field = true;
  l.hud = false;
  l.labels = true;
  return l;
}

struct Settings {
  scene::Layers layers = gui_default_layers();  // what the 3-D view draws (View menu)
  bool show_controls = true;                    // "Controls" window
  bool show_safety = true;                      // "Safety margins" window (DSM bars)
  bool show_plots = true;                       // "Plots" window
  bool show_phase = true;                       // "Phase plane" window
  bool show_lesson = true;                      // lesson explanation
  bool show_help = false;                       // F1 overlay
  double speed = 1.0;                           // simulated seconds per wall second, [1/16, 16]
  double plot_seconds = 10.0;                   // time span of the plots and trails, s, [1, 60]
  double trail_seconds = 4.0;                   // length of the trails, s, [0.5, 30]
  double history_seconds = 60.0;                // span of the timeline (docs/history.md), s, [1, 3600]
  int field_resolution = 16;  // arrows along the room's longer side in the navigation-field slice, [3, 25]
  double cam_yaw = -0.6, cam_pitch = 0.55, cam_distance = 0.0;  // last camera (distance 0: frame the room)
  std::string last_scenario;                                    // last opened scenario file
  std::string gamepad_mapping;  // mapping file chosen by the user (empty: assets/gamepad.yaml)

  // Reads `path` (missing file: defaults, true). false + message if it is malformed.
  Error load(const std::string& path);
  Error save(const std::string& path) const;
};

// $XDG_CONFIG_HOME/derg, else $HOME/.config/derg, else "" (created on save).
std::string default_config_dir();

}  // namespace derg::gui
