// Viewport overlays: the DSM comparison's four views, box selection, the drag readout.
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
                                          "Trajectory prediction (3.5)", "Invariant polygons (3.4)"};
    static_assert(sizeof kLabels / sizeof kLabels[0] == DsmCompare::kViews);
    const DsmCompare& c = *a.dsm_compare();
    const int vwi = DsmCompare::view_w(f.fb_w), vhi = DsmCompare::view_h(f.fb_h);
    const float vw = static_cast<float>(vwi), vh = static_cast<float>(vhi);
    // The four 3-D views in a 2 × 2 grid (GuiApp::render_scene drew them into textures; GL rows
    // are bottom-up).
    if (a.view_texture(0) && a.view_width() == vwi && a.view_height() == vhi)
      for (int k = 0; k < DsmCompare::kViews; ++k) {
        const float x = static_cast<float>(DsmCompare::view_x(k, f.fb_w)),
                    y = static_cast<float>(DsmCompare::view_y(k, f.fb_h));
        dl->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(a.view_texture(k))), ImVec2(x, y),
                     ImVec2(x + vw, y + vh), ImVec2(0.0f, 1.0f), ImVec2(1.0f, 0.0f));
      }
    // Light separators between the cells.
    for (int col = 1; col < DsmCompare::kCols; ++col)
      dl->AddRectFilled(ImVec2(vw * static_cast<float>(col) - 1.0f, 0),
                        ImVec2(vw * static_cast<float>(col) + 1.0f, static_cast<float>(f.fb_h)),
                        IM_COL32(200, 200, 200, 255));
    for (int row = 1; row < DsmCompare::kRows; ++row)
      dl->AddRectFilled(ImVec2(0, vh * static_cast<float>(row) - 1.0f),
                        ImVec2(static_cast<float>(f.fb_w), vh * static_cast<float>(row) + 1.0f),
                        IM_COL32(200, 200, 200, 255));
    const float menu = ImGui::GetFrameHeight() + 4.0f;
    const int sel = ui.selection.empty() ? 0 : ui.selection.front();
    for (int k = 0; k < DsmCompare::kViews; ++k) {
      const sim::Simulation& s = c.sim(k);
      const float x0 = static_cast<float>(DsmCompare::view_x(k, f.fb_w));
      const float y0 = static_cast<float>(DsmCompare::view_y(k, f.fb_h));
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
      // Top row: below the menu bar; bottom row: above the status bar (the lesson window sits on
      // the seam between the rows).
      const float box_h = 3.0f * lh + 10.0f;
      const ImVec2 p(x0 + vw - bw - 8.0f, y0 == 0.0f ? menu + 4.0f : y0 + vh - box_h - menu - 4.0f);
      dl->AddRectFilled(p, ImVec2(p.x + bw, p.y + box_h), IM_COL32(10, 12, 16, 210), 4.0f);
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
