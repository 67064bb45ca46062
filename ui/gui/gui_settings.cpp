#include "ui/gui/gui_settings.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace derg::gui {

std::string default_config_dir() {
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) return std::string(x) + "/derg";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.config/derg";
  return {};
}

namespace {
template <class T>
void get(const YAML::Node& n, const char* key, T& v) {
  if (const YAML::Node c = n[key]) v = c.as<T>();
}
}  // namespace

Error Settings::load(const std::string& path) {
  if (!std::filesystem::exists(path)) return {};
  try {
    const YAML::Node y = YAML::LoadFile(path);
    if (!y.IsMap()) {
      return Error{path + ": expected a map of settings"};
    }
    if (const YAML::Node l = y["layers"]) {
      get(l, "room", layers.room);
      get(l, "floor_grid", layers.floor_grid);
      get(l, "obstacles", layers.obstacles);
      get(l, "drones", layers.drones);
      get(l, "targets", layers.targets);
      get(l, "references", layers.references);
      get(l, "trails", layers.trails);
      get(l, "safety", layers.safety);
      get(l, "prediction", layers.prediction);
      get(l, "nav_field", layers.nav_field);
      get(l, "comm_graph", layers.comm_graph);
      get(l, "labels", layers.labels);
      get(l, "hud", layers.hud);
    }
    get(y, "show_controls", show_controls);
    get(y, "show_safety", show_safety);
    get(y, "show_plots", show_plots);
    get(y, "show_phase", show_phase);
    get(y, "show_lesson", show_lesson);
    get(y, "speed", speed);
    get(y, "plot_seconds", plot_seconds);
    get(y, "history_seconds", history_seconds);
    get(y, "trail_seconds", trail_seconds);
    get(y, "field_resolution", field_resolution);
    get(y, "cam_yaw", cam_yaw);
    get(y, "cam_pitch", cam_pitch);
    get(y, "cam_distance", cam_distance);
    get(y, "last_scenario", last_scenario);
    get(y, "gamepad_mapping", gamepad_mapping);
  } catch (const YAML::Exception& e) {
    return Error{path + ":" + std::to_string(e.mark.line + 1) + ": bad settings file: " + e.msg};
  }
  // Out-of-range values from an edited file are brought back into range.
  speed = std::clamp(speed, 1.0 / 16.0, 16.0);
  plot_seconds = std::clamp(plot_seconds, 1.0, 60.0);
  history_seconds = std::clamp(history_seconds, 1.0, 3600.0);
  trail_seconds = std::clamp(trail_seconds, 0.5, 30.0);
  field_resolution = std::clamp(field_resolution, 3, 25);
  cam_pitch = std::clamp(cam_pitch, -1.5, 1.5);
  cam_distance = std::clamp(cam_distance, 0.0, 200.0);
  return {};
}

Error Settings::save(const std::string& path) const {
  YAML::Emitter e;
  e << YAML::Comment("derg GUI settings (rewritten on exit)");
  e << YAML::BeginMap;
  e << YAML::Key << "layers" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "room" << YAML::Value << layers.room;
  e << YAML::Key << "floor_grid" << YAML::Value << layers.floor_grid;
  e << YAML::Key << "obstacles" << YAML::Value << layers.obstacles;
  e << YAML::Key << "drones" << YAML::Value << layers.drones;
  e << YAML::Key << "targets" << YAML::Value << layers.targets;
  e << YAML::Key << "references" << YAML::Value << layers.references;
  e << YAML::Key << "trails" << YAML::Value << layers.trails;
  e << YAML::Key << "safety" << YAML::Value << layers.safety;
  e << YAML::Key << "prediction" << YAML::Value << layers.prediction;
  e << YAML::Key << "nav_field" << YAML::Value << layers.nav_field;
  e << YAML::Key << "comm_graph" << YAML::Value << layers.comm_graph;
  e << YAML::Key << "labels" << YAML::Value << layers.labels;
  e << YAML::Key << "hud" << YAML::Value << layers.hud;
  e << YAML::EndMap;
  e << YAML::Key << "show_controls" << YAML::Value << show_controls;
  e << YAML::Key << "show_safety" << YAML::Value << show_safety;
  e << YAML::Key << "show_plots" << YAML::Value << show_plots;
  e << YAML::Key << "show_phase" << YAML::Value << show_phase;
  e << YAML::Key << "show_lesson" << YAML::Value << show_lesson;
  e << YAML::Key << "speed" << YAML::Value << speed;
  e << YAML::Key << "plot_seconds" << YAML::Value << plot_seconds;
  e << YAML::Key << "history_seconds" << YAML::Value << history_seconds;
  e << YAML::Key << "trail_seconds" << YAML::Value << trail_seconds;
  e << YAML::Key << "field_resolution" << YAML::Value << field_resolution;
  e << YAML::Key << "cam_yaw" << YAML::Value << cam_yaw;
  e << YAML::Key << "cam_pitch" << YAML::Value << cam_pitch;
  e << YAML::Key << "cam_distance" << YAML::Value << cam_distance;
  e << YAML::Key << "last_scenario" << YAML::Value << last_scenario;
  e << YAML::Key << "gamepad_mapping" << YAML::Value << gamepad_mapping;
  e << YAML::EndMap;
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  std::ofstream f(path);
  if (!f) {
    return Error{path + ": cannot write the settings file"};
  }
  f << e.c_str() << "\n";
  if (!f) return Error{path + ": writing the settings file failed"};
  return {};
}

}  // namespace derg::gui
