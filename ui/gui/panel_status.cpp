// The status bar: time, real-time factor, mode, notices.
#include "ui/gui/panels.h"

#include "core/governor/governor_settings.h"
#include "ui/gui/panel_util.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace derg::gui::panels {

void status(GuiApp& a, UiState& ui, FrameState& f, int w, int h) {
  const float bh = ImGui::GetFrameHeight() + 6.0f;
  ImGui::SetNextWindowPos(ImVec2(0, static_cast<float>(h) - bh));
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(w), bh));
  ImGui::SetNextWindowBgAlpha(0.8f);
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus);
  const sim::Simulation& s = a.shown();
  const auto& g = s.config().governor;
  ImGui::Text("t %.2f s | RTF %.2fx (speed %.3gx)%s |", s.time(), a.real_time_factor(), ui.settings.speed,
              a.paused() ? " PAUSED" : "");
  ImGui::SameLine();
  if (s.config().use_governor)
    ImGui::TextColored(ImVec4(0.5f, 0.9f, 0.6f, 1), "governor ON (%s, %s)",
                       governor::kDsmTypeNames[static_cast<int>(g.dsm)],
                       governor::kProtocolNames[static_cast<int>(g.protocol)]);
  else ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "governor OFF");
  ImGui::SameLine();
  const std::uint64_t viol = s.violation_count();
  if (viol) ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "| violations %llu", static_cast<unsigned long long>(viol));
  else ImGui::Text("| violations 0");
  ImGui::SameLine();
  ImGui::Text("| frame %.1f ms |", a.times().avg_frame_ms);
  ImGui::SameLine();
  if (f.pad.present) ImGui::Text("gamepad: %s", f.pad.name.c_str());
  else ImGui::TextDisabled("no gamepad found: mouse and keyboard work (F1)");
  if (a.estopped()) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "| EMERGENCY STOP");
  }
  int off = 0, landing = 0;
  for (int i = 0; i < s.num_agents(); ++i) {
    off += s.mode(i) == sim::FlightMode::Disarmed;
    landing += s.mode(i) == sim::FlightMode::Landing;
  }
  if (off) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1), "| motors off: %d", off);
  }
  if (landing) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1), "| landing: %d", landing);
  }
  int stalled = 0;
  for (const sim::AgentRecord& r : s.record().agents) stalled += r.stalled;
  if (stalled) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.65f, 0.2f, 1), "| stalled: %d", stalled);
  }
  // Drones whose inner loop left the model-gap envelope within the last second (robustness §5).
  int gap = 0;
  for (const sim::AgentRecord& r : s.record().agents) gap += s.record().t - r.inner_flag_t < 1.0;
  if (gap) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.3f, 1), "| model gap: %d", gap);
  }
  if (a.recording()) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "| REC");
  }
  if (ui.notice_time > 0.0 && !ui.notice.empty()) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "| %s", font_safe(ui.notice).c_str());
  }
  ImGui::End();
}

}  // namespace derg::gui::panels
