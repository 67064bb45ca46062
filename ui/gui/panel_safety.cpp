// The Safety panel: per-drone DSM bars naming the active constraint.
#include "ui/gui/panels.h"

#include "core/scene/scene_builder.h"
#include "ui/gui/panel_util.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace derg::gui::panels {

namespace {
// How long an inner-loop flag (sim::AgentRecord::inner_flag_t) stays on screen, s: a flag of a
// single 2 ms step would otherwise not be seen.
constexpr double kInnerFlagHold = 1.0;
}  // namespace

void safety(GuiApp& a, UiState& ui, FrameState& f) {
  if (!ui.settings.show_safety) return;
  place(8, 506, 300, std::max(200.0f, static_cast<float>(f.fb_h) - 540.0f));
  if (!ImGui::Begin("Safety margins", &ui.settings.show_safety)) {
    ImGui::End();
    return;
  }
  const sim::Simulation& s = a.shown();
  const sim::StepRecord rec = scene::current_record(s);
  const double kappa = s.config().governor.kappa;
  const bool on = s.config().use_governor;
  ImGui::TextDisabled("bar: Delta / kappa (speed allowed to v); text: active constraint");
  const float w = ImGui::GetContentRegionAvail().x;
  // Movers (docs/theory.md §15): clearance to them, and whether one broke its stated bound.
  if (!rec.movers.empty()) {
    ImGui::Text("movers: %zu   clearance to a mover: %.2f m", rec.movers.size(), rec.min_mover_clearance);
    if (s.mover_bound_exceeded() > 0)
      ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.3f, 1.0f), "mover faster than its bound: %llu steps (no guarantee)",
                         static_cast<unsigned long long>(s.mover_bound_exceeded()));
    if (s.mover_cornered() > 0)
      ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.3f, 1.0f), "cornered by a mover: %llu agent-steps (no room to retreat)",
                         static_cast<unsigned long long>(s.mover_cornered()));
    ImGui::Separator();
  }
  // Selected drone's terms first.
  if (!on) {
    ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.3f, 1.0f), "governor off: direct mode, nothing keeps the drones safe");
    ImGui::Separator();
  } else if (!ui.selection.empty() && ui.selection.front() < static_cast<int>(rec.agents.size()) &&
             s.mode(ui.selection.front()) == sim::FlightMode::Disarmed) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.75f, 0.3f, 1.0f));
    ImGui::TextWrapped("%s: motors off (landed or stopped); Take off to fly again",
                       agent_name(s.config(), ui.selection.front()).c_str());
    ImGui::PopStyleColor();
    ImGui::Separator();
  } else if (!ui.selection.empty() && ui.selection.front() < static_cast<int>(rec.agents.size()) &&
             s.hand_flown(ui.selection.front())) {
    // Outside the governor (docs/theory.md §15): no DSM terms; the others keep out of its reach.
    const int i = ui.selection.front();
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.6f, 0.2f, 1.0f));
    ImGui::TextWrapped(
        "%s: flown by hand, outside the governor (no DSM terms); the others keep out of where "
        "it can go at %.2f m/s within %.2f s",
        agent_name(s.config(), i).c_str(), s.config().agents[static_cast<std::size_t>(i)].hand_flown.max_speed,
        s.config().mover_horizon);
    ImGui::PopStyleColor();
    ImGui::Separator();
  } else if (!ui.selection.empty() && ui.selection.front() < static_cast<int>(rec.agents.size())) {
    const int i = ui.selection.front();
    const auto& g = rec.agents[static_cast<std::size_t>(i)].gov;
    ImGui::Text("%s: each DSM term", agent_name(s.config(), i).c_str());
    for (int k = 0; k < governor::kDsmCount; ++k) {
      const double d = g.dsm[static_cast<std::size_t>(k)];
      char txt[96];
      if (d >= 0.5 * governor::kDsmInactive)
        std::snprintf(txt, sizeof txt, "%-15s  inactive", governor::kDsmNames[static_cast<std::size_t>(k)]);
      else std::snprintf(txt, sizeof txt, "%-15s %7.3f m/s", governor::kDsmNames[static_cast<std::size_t>(k)], d);
      ImU32 c = kTermColors[k];
      if (k == g.active) c = (c & 0x00FFFFFF) | 0xFF000000;
      else c = (c & 0x00FFFFFF) | 0x70000000;
      char id[24];
      std::snprintf(id, sizeof id, "term%d", k);
      bar(id, d >= 0.5 * governor::kDsmInactive ? 1.0f : static_cast<float>(d / kappa), c, txt, w, k == g.active);
    }
    // Why it waits (docs/theory.md §14).
    const sim::AgentRecord& sr = rec.agents[static_cast<std::size_t>(i)];
    if (sr.stalled) {
      ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.65f, 0.2f, 1.0f));
      ImGui::TextWrapped("stalled %.1f s: %s", sr.stalled_for, scene::stall_reason(sr).c_str());
      ImGui::PopStyleColor();
    }
    // The inner loop left what the margins assume (docs/robustness.md §5), within the last second.
    if (rec.t - sr.inner_flag_t < kInnerFlagHold) {
      ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.4f, 0.3f, 1.0f));
      ImGui::TextWrapped(
          "outside the model-gap envelope %.1f s ago: torque share %.4f N (reserve %.4f N), "
          "thrust axis %.1f deg off the demanded force",
          rec.t - sr.inner_flag_t, sr.torque_share, s.config().governor.motor_torque_reserve,
          sr.axis_angle * 180.0 / M_PI);
      ImGui::PopStyleColor();
    }
    ImGui::Separator();
  }
  // Every drone (clipped list for large swarms).
  ImGui::BeginChild("drones");
  ImGuiListClipper clip;
  clip.Begin(static_cast<int>(rec.agents.size()));
  while (clip.Step()) {
    for (int i = clip.DisplayStart; i < clip.DisplayEnd; ++i) {
      const auto& ar = rec.agents[static_cast<std::size_t>(i)];
      const double m = on ? scene::agent_margin(s.config(), ar) : 0.0;
      char txt[160];
      const sim::FlightMode fm = s.mode(i);
      if (fm == sim::FlightMode::Disarmed) {  // no governor runs: no Δ and no active term to show
        std::snprintf(txt, sizeof txt, "%-5s    --  [motors off]%s", agent_name(s.config(), i).c_str(),
                      ar.violation ? "  VIOLATION" : "");
      } else if (s.hand_flown(i)) {
        std::snprintf(txt, sizeof txt, "%-5s    --  [by hand]%s", agent_name(s.config(), i).c_str(),
                      ar.violation ? "  VIOLATION" : "");
      } else {
        const char* mode_txt = fm == sim::FlightMode::Landing ? "  [landing]" : ar.stalled ? "  [stalled]" : "";
        const char* gap_txt = rec.t - ar.inner_flag_t < kInnerFlagHold ? "  [MODEL GAP]" : "";
        std::snprintf(txt, sizeof txt, "%-5s %5.2f  %s%s%s%s", agent_name(s.config(), i).c_str(),
                      on ? ar.gov.delta : 0.0, active_name(s.config(), ar, on).c_str(), mode_txt, gap_txt,
                      ar.violation ? "  VIOLATION" : "");
      }
      const bool sel = std::binary_search(ui.selection.begin(), ui.selection.end(), i);
      char id[24];
      std::snprintf(id, sizeof id, "a%d", i);
      if (bar(id, on ? static_cast<float>(m) : 1.0f,
              on ? col(scene::margin_color(m), 0.85f) : IM_COL32(150, 40, 40, 255), txt,
              ImGui::GetContentRegionAvail().x, sel))
        a.select({i});
    }
  }
  ImGui::EndChild();
  ImGui::End();
}

}  // namespace derg::gui::panels
