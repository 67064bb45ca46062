// The Lesson panel: the open lesson's text (and, in the DSM comparison, its controls).
#include "ui/gui/panels.h"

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

void lesson(GuiApp& a, UiState& ui, FrameState& f) {
  if (a.lesson() < 0 || !ui.settings.show_lesson) return;
  const Lesson& l = lessons()[static_cast<std::size_t>(a.lesson())];
  if (a.dsm_compare()) {
    // Below the three views, centred.
    const float w = static_cast<float>(f.fb_w), h = static_cast<float>(f.fb_h);
    ImGui::SetNextWindowPos(ImVec2(0.5f * w, h - 34.0f), ImGuiCond_Appearing, ImVec2(0.5f, 1.0f));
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
