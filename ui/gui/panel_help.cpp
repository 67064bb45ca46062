// The help overlay (F1): keys, mouse and gamepad.
#include "ui/gui/panels.h"

#include "ui/gui/panel_util.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace derg::gui::panels {

void help(GuiApp& a, UiState& ui, FrameState& f) {
  if (!ui.settings.show_help) return;
  const ImVec2 c(static_cast<float>(f.fb_w) * 0.5f, static_cast<float>(f.fb_h) * 0.5f);
  ImGui::SetNextWindowPos(c, ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.94f);
  if (!ImGui::Begin("Help (F1)", &ui.settings.show_help,
                    ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return;
  }
  static const char* const rows[][2] = {
      {"Mouse", ""},
      {"  left click", "select a drone (Shift/Ctrl: add or remove)"},
      {"  left drag on a drone/target", "move its target on the horizontal plane (the selected group keeps its shape)"},
      {"  Shift + left drag", "change the target's altitude"},
      {"  wheel while dragging", "change the altitude"},
      {"  left drag on empty space", "box-select (Shift: add)"},
      {"  right drag", "orbit the camera"},
      {"  middle drag / Shift + right drag", "pan"},
      {"  wheel", "zoom"},
      {"Keyboard", ""},
      {"  W/S, A/D, R/F", "move the selected targets forward/back, left/right, up/down (Shift: faster)"},
      {"  Tab / Shift+Tab", "next / previous drone"},
      {"  T (hold 1 s)", "take off all (motors on again after a landing or a stop)"},
      {"  L (hold 1 s)", "land all: down to the floor, motors off at touch-down"},
      {"  X X (press twice)", "emergency stop: motors off, drones fall; again: unlock teleop"},
      {"  Space", "pause / run (on the timeline: resume from the instant shown)"},
      {"  Right", "single step (pauses); on the timeline: one frame forward"},
      {"  Left", "timeline: one frame back (pauses; every layer as it was)"},
      {"  Home / End", "timeline: oldest / newest instant kept"},
      {"  + / -", "speed x2 / x0.5"},
      {"  Backspace", "reset"},
      {"  G", "governor on / off (direct mode)"},
      {"  0 / 1 / 2 / 3", "camera: default / top / front / side"},
      {"  Esc / Ctrl+A", "clear selection / select all"},
      {"  Ctrl+P", "screenshot (PNG)"},
      {"  F9", "start / stop video (ffmpeg)"},
      {"  F1", "this help"},
      {"Gamepad (assets/gamepad.yaml, remappable)", ""},
      {"  left stick", "move the selected targets horizontally (camera-relative)"},
      {"  right stick up/down", "altitude"},
      {"  RB / LB", "next / previous drone"},
      {"  Start (hold 1 s) / Back (hold 1 s)", "take off / land all"},
      {"  B B (press twice)", "emergency stop (motors off) / unlock"},
  };
  if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) {
    for (const auto& r : rows) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      if (r[1][0] == '\0') ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "%s", r[0]);
      else ImGui::TextUnformatted(r[0]);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(r[1]);
    }
    ImGui::EndTable();
  }
  const auto& m = a.gamepad_mapping();
  ImGui::TextDisabled("gamepad mapping: %s", m.source.empty() ? "built-in defaults" : m.source.c_str());
  ImGui::End();
}

}  // namespace derg::gui::panels
