// The Timeline panel (docs/history.md): the slider over the session's history, stepping one entry
// forward or back, resuming from the instant shown. Shown while paused or scrubbing; the
// operations are GuiApp's (gui_timeline.cpp).
#include "core/scenario/history.h"
#include "ui/gui/panels.h"
#include "ui/gui/timeline.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

namespace derg::gui::panels {

void timeline(GuiApp& a, UiState&, FrameState& f, int w, int h) {
  const scenario::History* hist = a.timeline().history();
  if (a.dsm_compare() || !hist || hist->empty()) return;
  const bool scrub = a.timeline().scrubbing();
  if (!scrub && !a.paused()) return;                 // shown while paused or scrubbing
  const float bar = ImGui::GetFrameHeight() + 6.0f;  // the status bar below it
  // Between the default left panels (Controls, Safety margins: 8 + 300 px) and right ones
  // (Plots, Phase plane: 388 px), or the whole width when the window is narrow.
  const float left = 316.0f, right = 396.0f, fw = static_cast<float>(w);
  const float room = fw - left - right;
  const float width = room >= 460.0f ? std::min(room, 900.0f) : std::max(200.0f, fw - 16.0f);
  const float x = room >= 460.0f ? left + (room - width) * 0.5f : 8.0f;
  ImGui::SetNextWindowPos(ImVec2(x, static_cast<float>(h) - bar - 8.0f), ImGuiCond_Always, ImVec2(0.0f, 1.0f));
  ImGui::SetNextWindowSize(ImVec2(width, 0.0f));
  ImGui::SetNextWindowBgAlpha(0.88f);
  // Appearing at a pause it takes no focus, so the keys (W/S, Left/Right...) stay with the app.
  ImGui::Begin("Timeline", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
  const std::size_t n = hist->size();
  const std::size_t k = a.timeline().shown();
  if (ImGui::Button("|<")) a.scrub_to(-1.0);
  ImGui::SameLine();
  if (ImGui::Button("<")) a.scrub_step(-1);
  ImGui::SameLine();
  if (ImGui::Button(">")) {
    if (scrub && k + 1 < n) a.scrub_step(+1);
    else if (scrub) a.resume_from_shown();
    else {
      ++f.step_requests;  // live and paused: one step
    }
  }
  ImGui::SameLine();
  if (ImGui::Button(">|")) a.scrub_to(1e300);
  ImGui::SameLine();
  // The slider: one position per entry, the time shown as its label.
  int pos = static_cast<int>(scrub ? k : n - 1);
  char label[64];
  std::snprintf(label, sizeof label, "t = %.2f s", scrub ? hist->time(k) : a.simulation().time());
  ImGui::SetNextItemWidth(std::max(100.0f, ImGui::GetContentRegionAvail().x -
                                               ImGui::CalcTextSize("Resume from here").x -
                                               3.0f * ImGui::GetStyle().ItemSpacing.x));
  if (ImGui::SliderInt("##time", &pos, 0, static_cast<int>(n) - 1, label))
    a.scrub_to(hist->time(static_cast<std::size_t>(pos)));
  ImGui::SameLine();
  ImGui::BeginDisabled(!scrub);
  if (ImGui::Button("Resume from here") && a.resume_from_shown()) a.set_paused(false);
  ImGui::EndDisabled();
  const double mib = static_cast<double>(hist->bytes()) / (1024.0 * 1024.0);
  const double span = n > 1 ? hist->time(n - 1) - hist->time(0) : 0.0;
  if (scrub) {
    ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "PAST: t = %.2f s of %.2f s, as it was drawn then",
                       hist->time(k), hist->time(n - 1));
    ImGui::TextDisabled("Left/Right: one frame. Home/End: oldest/newest.");
    ImGui::TextDisabled("Space or any command: resume here (later inputs dropped).");
  } else {
    ImGui::TextDisabled("Left: look back. %.1f s kept (%zu frames of %.0f ms), %.1f MiB", span, n,
                        1000.0 * hist->period(), mib);
  }
  ImGui::End();
}

}  // namespace derg::gui::panels
