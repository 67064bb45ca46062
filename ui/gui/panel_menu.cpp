// The menu bar: File, Lessons, View, Help.
#include "ui/gui/panels.h"

#include "core/scene/scene_builder.h"
#include "ui/gui/lessons.h"
#include "ui/gui/panel_util.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace derg::gui::panels {

void menu(GuiApp& a, UiState& ui, FrameState& f) {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open default scenario")) {
      if (const Error e = a.open_scenario("")) a.notify(e.message, 6.0);
    }
    if (ImGui::MenuItem("Screenshot", "Ctrl+P")) f.screenshot_request = ui.shot_buf;
    if (ImGui::MenuItem(a.recording() ? "Stop video" : "Start video", "F9")) {
      if (a.recording()) a.stop_video();
      else {
        if (const Error e = a.start_video(ui.video_buf, f.fb_w, f.fb_h)) a.notify(e.message, 6.0);
      }
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Quit")) f.quit = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Lessons")) {
    const auto& ls = lessons();
    for (int i = 0; i < static_cast<int>(ls.size()); ++i) {
      if (ImGui::MenuItem(ls[static_cast<std::size_t>(i)].title, nullptr, a.lesson() == i)) {
        if (const Error e = a.open_lesson(i)) a.notify(e.message, 5.0);
      }
    }
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    scene::Layers& l = ui.settings.layers;
    ImGui::MenuItem("Room", nullptr, &l.room);
    ImGui::MenuItem("Floor grid", nullptr, &l.floor_grid);
    ImGui::MenuItem("Obstacles", nullptr, &l.obstacles);
    ImGui::MenuItem("Drones (actual position)", nullptr, &l.drones);
    ImGui::MenuItem("Targets r", nullptr, &l.targets);
    ImGui::MenuItem("Applied references v", nullptr, &l.references);
    ImGui::MenuItem("Trails", nullptr, &l.trails);
    ImGui::MenuItem("Safety spheres / tubes", nullptr, &l.safety);
    ImGui::MenuItem("Predicted trajectory", nullptr, &l.prediction);
    ImGui::MenuItem("Navigation field (selected drone)", nullptr, &l.nav_field);
    ImGui::SetNextItemWidth(120.0f);
    ImGui::SliderInt("field arrows per side", &ui.settings.field_resolution, 3, 25);
    ImGui::MenuItem("Communication graph", nullptr, &l.comm_graph);
    ImGui::MenuItem("Labels (up to 30 drones)", nullptr, &l.labels);
    ImGui::MenuItem("HUD in the 3-D view", nullptr, &l.hud);
    ImGui::Separator();
    ImGui::MenuItem("Controls", nullptr, &ui.settings.show_controls);
    ImGui::MenuItem("Safety margins", nullptr, &ui.settings.show_safety);
    ImGui::MenuItem("Plots", nullptr, &ui.settings.show_plots);
    ImGui::MenuItem("Phase plane", nullptr, &ui.settings.show_phase);
    ImGui::MenuItem("Lesson", nullptr, &ui.settings.show_lesson);
    ImGui::Separator();
    if (ImGui::MenuItem("Camera: default", "0")) a.set_camera_preset(0, f.fb_w, f.fb_h);
    if (ImGui::MenuItem("Camera: top", "1")) a.set_camera_preset(1, f.fb_w, f.fb_h);
    if (ImGui::MenuItem("Camera: front", "2")) a.set_camera_preset(2, f.fb_w, f.fb_h);
    if (ImGui::MenuItem("Camera: side", "3")) a.set_camera_preset(3, f.fb_w, f.fb_h);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::MenuItem("Controls overlay", "F1", &ui.settings.show_help);
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

}  // namespace derg::gui::panels
