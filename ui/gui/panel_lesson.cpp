// The Lesson panel: the open lesson's text (and, in the DSM comparison, its controls).
#include "ui/gui/panels.h"

#include "ui/gui/lessons.h"
#include "ui/gui/panel_util.h"

#include "core/scenario/inputs.h"
#include "core/scenario/session.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace derg::gui::panels {

namespace {

// The lesson's suggested settings as buttons (the one in force highlighted), then what the run
// measured so far: the same figures `derg run` writes to summary.json, so the lesson text's
// numbers can be checked on screen.
void steps(GuiApp& a, const Lesson& l) {
  const sim::Simulation& s = a.simulation();
  const bool on = s.config().use_governor;
  for (std::size_t k = 0; k < l.steps.size(); ++k) {
    governor::GovernorConfig g = s.config().governor;
    l.steps[k].apply(g);
    const bool active = on && scenario::governor_changes(0.0, s.config(), on, g, on).empty();
    if (k > 0) ImGui::SameLine();
    if (active) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.2f, 0.55f, 0.3f, 1.0f));
    if (ImGui::Button(l.steps[k].label)) {
      if (const Error e = a.apply_lesson_step(static_cast<int>(k))) a.notify(e.message, 5.0);
    }
    if (active) ImGui::PopStyleColor();
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("apply this setting and restart the run at t = 0");
  }
  ImGui::SameLine();
  ImGui::Text("t = %.1f s", s.time());
  // Arrival: every drone that was given a target is settled at its last one (summary.json's
  // settling time, measured from the target change).
  const scenario::RunSummary sum = a.run_summary();
  int moved = 0, settled = 0, stalled = 0;
  double last = 0.0;
  for (const scenario::AgentSummary& as : sum.per_agent) {
    if (as.settles.empty()) continue;
    ++moved;
    const scenario::Settle& st = as.settles.back();
    if (st.time) {
      ++settled;
      last = std::max(last, st.t_change + *st.time);
    }
  }
  for (const sim::AgentRecord& r : s.record().agents) stalled += r.stalled;
  if (moved > 0 && settled == moved)
    ImGui::TextColored(ImVec4(0.5f, 0.95f, 0.5f, 1.0f), "all %d arrived (within %.2f m) at t = %.1f s", moved,
                       sum.settle_tolerance, last);
  else ImGui::Text("arrived (within %.2f m): %d of %d", sum.settle_tolerance, settled, moved);
  ImGui::SameLine();
  if (stalled > 0) ImGui::TextColored(ImVec4(1.0f, 0.65f, 0.2f, 1.0f), "| stalled now: %d", stalled);
  else ImGui::Text("| stalled now: 0");
  ImGui::Text("most stalled %d | violations %llu", sum.stalled_max, static_cast<unsigned long long>(sum.violations));
  if (sum.violations > 0) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.3f, 1.0f), "UNSAFE");
  }
  // Centre distances (contact below twice the agent radius) and body clearance (negative: inside).
  // (1e9: nothing measured yet, e.g. no pair close enough.)
  char sep[32] = "-", clear[32] = "-";
  if (sum.min_separation < 1e8) std::snprintf(sep, sizeof sep, "%.3f m", sum.min_separation);
  if (sum.min_clearance < 1e8) std::snprintf(clear, sizeof clear, "%.3f m", sum.min_clearance);
  ImGui::Text("min separation %s | min wall clearance %s", sep, clear);
  ImGui::Separator();
}

}  // namespace

void lesson(GuiApp& a, UiState& ui, FrameState& f) {
  if (a.lesson() < 0 || !ui.settings.show_lesson) return;
  const Lesson& l = lessons()[static_cast<std::size_t>(a.lesson())];
  if (a.dsm_compare()) {
    // Centred on the seam between the two rows of views, where each view shows the room's floor
    // and ceiling rather than the drones.
    const float w = static_cast<float>(f.fb_w), h = static_cast<float>(f.fb_h);
    ImGui::SetNextWindowPos(ImVec2(0.5f * w, 0.5f * h), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowSize(ImVec2(std::min(760.0f, w - 20.0f), 190.0f), ImGuiCond_Appearing);
  } else {
    place(318, 28, 430, 250);
  }
  if (!ImGui::Begin("Lesson", &ui.settings.show_lesson)) {
    ImGui::End();
    return;
  }
  ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "%s", l.title);
  ImGui::Separator();
  if (!l.steps.empty()) steps(a, l);
  ImGui::TextWrapped("%s", l.text);
  if (a.dsm_compare()) {
    ImGui::Separator();
    if (ImGui::Button(a.paused() ? "Run (Space)" : "Pause (Space)")) a.set_paused(!a.paused());
    ImGui::SameLine();
    if (ImGui::Button("Reset (Backspace)")) a.reset();
    ImGui::SameLine();
    ImGui::Text("t = %.2f s", a.simulation().time());
  }
  ImGui::End();
}

}  // namespace derg::gui::panels
