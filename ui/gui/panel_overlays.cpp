// Viewport overlays: the DSM comparison's three views, box selection, the drag readout.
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

void overlays(GuiApp& a, UiState& ui, FrameState& f) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  if (a.dsm_compare()) {
    // The DSM comparison: a label per view with its DSM type, Δ and arrival time.
    static const char* const kLabels[] = {"Traditional Lyapunov (3.2)", "Optimally aligned Lyapunov (3.3)",
                                          "Trajectory prediction (3.5)"};
    const DsmCompare& c = *a.dsm_compare();
    const float vw = static_cast<float>(f.fb_w / DsmCompare::kViews);
    const float top = ImGui::GetFrameHeight() + 4.0f;
    // The three 3-D views (GuiApp::render_scene drew them into textures; GL rows are bottom-up).
    if (a.view_texture(0) && a.view_width() == f.fb_w / DsmCompare::kViews && a.view_height() == f.fb_h)
      for (int k = 0; k < DsmCompare::kViews; ++k)
        dl->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(a.view_texture(k))),
                     ImVec2(vw * static_cast<float>(k), 0.0f),
                     ImVec2(vw * static_cast<float>(k + 1), static_cast<float>(f.fb_h)), ImVec2(0.0f, 1.0f),
                     ImVec2(1.0f, 0.0f));
    const int sel = ui.selection.empty() ? 0 : ui.selection.front();
    for (int k = 0; k < DsmCompare::kViews; ++k) {
      const sim::Simulation& s = c.sim(k);
      const float x0 = vw * static_cast<float>(k);
      if (k > 0)
        dl->AddRectFilled(ImVec2(x0 - 1.0f, 0), ImVec2(x0 + 1.0f, static_cast<float>(f.fb_h)),
                          IM_COL32(200, 200, 200, 255));
      char l2[96], l3[96];
      const sim::StepRecord rec = scene::current_record(s);
      const double delta =
          sel < static_cast<int>(rec.agents.size()) ? rec.agents[static_cast<std::size_t>(sel)].gov.delta : 0.0;
      std::snprintf(l2, sizeof l2, "Delta = %.2f m/s   t = %.2f s", delta, s.time());
      if (c.arrival(k)) std::snprintf(l3, sizeof l3, "arrived in %.2f s", *c.arrival(k));
      else if (c.since_change(k) > 0.0) std::snprintf(l3, sizeof l3, "on the way: %.2f s", c.since_change(k));
      else std::snprintf(l3, sizeof l3, "waiting for a target change");
      const float lh = ImGui::GetTextLineHeight();
      const float bw = std::min(vw - 16.0f, 250.0f);
      const ImVec2 p(x0 + vw - bw - 8.0f, top + 4.0f);
      dl->AddRectFilled(p, ImVec2(p.x + bw, p.y + 3.0f * lh + 10.0f), IM_COL32(10, 12, 16, 210), 4.0f);
      dl->AddText(ImVec2(p.x + 6, p.y + 4), IM_COL32(255, 215, 100, 255),
                  kLabels[static_cast<int>(s.config().governor.dsm)]);
      dl->AddText(ImVec2(p.x + 6, p.y + 4 + lh), IM_COL32(230, 230, 230, 255), l2);
      dl->AddText(ImVec2(p.x + 6, p.y + 4 + 2 * lh),
                  c.arrival(k) ? IM_COL32(120, 230, 150, 255) : IM_COL32(230, 230, 230, 255), l3);
    }
  }
  if (a.mouse().box_selecting()) {
    double x0, y0, x1, y1;
    a.mouse().box(x0, y0, x1, y1);
    dl->AddRectFilled(ImVec2(static_cast<float>(x0), static_cast<float>(y0)),
                      ImVec2(static_cast<float>(x1), static_cast<float>(y1)), IM_COL32(100, 160, 255, 40));
    dl->AddRect(ImVec2(static_cast<float>(x0), static_cast<float>(y0)),
                ImVec2(static_cast<float>(x1), static_cast<float>(y1)), IM_COL32(120, 180, 255, 220));
  }
  const ImVec2 m = ImGui::GetIO().MousePos;
  if (a.mouse().dragging()) {
    const Vec3 p = a.mouse().drag_anchor();
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s (%.2f, %.2f, %.2f) m", a.mouse().altitude_mode() ? "altitude" : "target", p.x(),
                  p.y(), p.z());
    dl->AddText(ImVec2(m.x + 16, m.y + 8), IM_COL32(255, 240, 120, 255), buf);
  } else if (a.mouse().hover() >= 0 && !ImGui::GetIO().WantCaptureMouse) {
    const std::string nm = agent_name(a.simulation().config(), a.mouse().hover());
    dl->AddText(ImVec2(m.x + 16, m.y + 8), IM_COL32(200, 230, 255, 255), nm.c_str());
  }
}

}  // namespace derg::gui::panels
