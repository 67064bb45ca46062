// The Phase plane panel: error vs error rate of the selected drone along the most
// constraining direction, with the level set V ≤ Γ (docs/theory.md §3.2) or, with the invariance
// DSM, the invariant polygon (§3.4).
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

void phase(GuiApp& a, UiState& ui, FrameState& f) {
  if (!ui.settings.show_phase) return;
  place(static_cast<float>(f.fb_w) - 388.0f, 426, 380, 330);
  if (!ImGui::Begin("Phase plane", &ui.settings.show_phase)) {
    ImGui::End();
    return;
  }
  const sim::Simulation& s = a.shown();
  const int sel = ui.selection.empty() ? -1 : ui.selection.front();
  const sim::StepRecord rec = scene::current_record(s);
  if (sel < 0 || sel >= static_cast<int>(rec.agents.size())) {
    ImGui::TextDisabled("select a drone");
    ImGui::End();
    return;
  }
  // The inset of the selected drone only, from its update's diagnostics (docs/theory.md §3.2).
  const governor::PhasePlane g =
      governor::phase_plane(s.governor_model(), rec.agents[static_cast<std::size_t>(sel)].gov);
  if (!s.config().use_governor || g.term < 0) {
    ImGui::TextDisabled(!s.config().use_governor                   ? "governor off: no level set"
                        : s.mode(sel) == sim::FlightMode::Disarmed ? "motors off: no governor, no level set"
                                                                   : "no level set evaluated yet");
    ImGui::End();
    return;
  }
  // Level set {x : xᵀ P x ≤ Γ} of the term along `dir` (docs/theory.md §3.1/3.2).
  const double p00 = g.P[0], p01 = 0.5 * (g.P[1] + g.P[2]), p11 = g.P[3];
  const double det = p00 * p11 - p01 * p01;
  const double Gam = std::max(g.Gamma, 0.0);
  ImGui::Text("%s: e = (p - v).n, e_dot = p_dot.n; term: %s", agent_name(s.config(), sel).c_str(),
              governor::kDsmNames[static_cast<std::size_t>(std::clamp(g.term, 0, governor::kDsmCount - 1))]);
  ImGui::Text("n = (%.2f, %.2f, %.2f)   V = %.4f   Gamma = %.4f   V/Gamma = %.2f", g.dir.x(), g.dir.y(), g.dir.z(), g.V,
              Gam, Gam > 0 ? g.V / Gam : 0.0);
  const bool poly = !g.polygon.empty();  // the invariance DSM's polygon (§3.4) instead of the ellipse
  if (!poly && !(det > 0.0 && p00 > 0.0)) {
    ImGui::TextDisabled("P not positive definite");
    ImGui::End();
    return;
  }
  // Extents of the ellipse: |e| ≤ √(Γ (P⁻¹)₀₀), |ė| ≤ √(Γ (P⁻¹)₁₁).
  double ex = poly ? 0.0 : std::sqrt(Gam * p11 / det), ey = poly ? 0.0 : std::sqrt(Gam * p00 / det);
  for (const auto& q : g.polygon) {
    ex = std::max(ex, std::abs(q[0]));
    ey = std::max(ey, std::abs(q[1]));
  }
  double sx = std::max({ex, std::abs(g.e), 0.02}) * 1.3;
  double sy = std::max({ey, std::abs(g.edot), 0.02}) * 1.3;
  for (const auto& q : ui.plots.phase_trail) {
    sx = std::max(sx, 1.1 * std::abs(static_cast<double>(q[0])));
    sy = std::max(sy, 1.1 * std::abs(static_cast<double>(q[1])));
  }
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float size = std::max(120.0f, std::min(avail.x, avail.y - 20.0f));
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("phase", ImVec2(avail.x, size));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 c(p.x + avail.x * 0.5f, p.y + size * 0.5f);
  const float hx = avail.x * 0.5f - 6.0f, hy = size * 0.5f - 6.0f;
  auto to_px = [&](double e, double ed) {
    return ImVec2(c.x + static_cast<float>(e / sx) * hx, c.y - static_cast<float>(ed / sy) * hy);
  };
  dl->AddRectFilled(ImVec2(c.x - hx - 4, c.y - hy - 4), ImVec2(c.x + hx + 4, c.y + hy + 4), IM_COL32(25, 27, 32, 255));
  dl->AddLine(ImVec2(c.x - hx, c.y), ImVec2(c.x + hx, c.y), IM_COL32(90, 90, 100, 255));
  dl->AddLine(ImVec2(c.x, c.y - hy), ImVec2(c.x, c.y + hy), IM_COL32(90, 90, 100, 255));
  // Ellipse boundary xᵀPx = Γ: x = √Γ L⁻ᵀ u with P = L Lᵀ (Cholesky), u on the unit circle; or
  // the invariant polygon's vertices.
  std::vector<ImVec2> pts;
  for (const auto& q : g.polygon) pts.push_back(to_px(q[0], q[1]));
  if (!poly) {
    const double l00 = std::sqrt(p00), l10 = p01 / l00, l11 = std::sqrt(std::max(p11 - l10 * l10, 1e-300));
    for (int k = 0; k < 96; ++k) {
      const double th = 2.0 * M_PI * k / 96.0;
      const double u0 = std::cos(th), u1 = std::sin(th);
      // Solve Lᵀ x = u: x1 = u1/l11, x0 = (u0 − l10 x1)/l00.
      const double x1 = u1 / l11, x0 = (u0 - l10 * x1) / l00;
      pts.push_back(to_px(std::sqrt(Gam) * x0, std::sqrt(Gam) * x1));
    }
  }
  dl->AddConvexPolyFilled(pts.data(), static_cast<int>(pts.size()), IM_COL32(60, 200, 120, 50));
  dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), IM_COL32(80, 230, 140, 255), ImDrawFlags_Closed, 2.0f);
  // Recent states and the current one, coloured by V/Γ.
  std::vector<ImVec2> tr;
  for (const auto& q : ui.plots.phase_trail) tr.push_back(to_px(q[0], q[1]));
  if (tr.size() > 1) dl->AddPolyline(tr.data(), static_cast<int>(tr.size()), IM_COL32(200, 200, 255, 140), 0, 1.5f);
  const double ratio = Gam > 0 ? g.V / Gam : 1.0;
  const ImU32 dot = col(scene::margin_color(1.0 - ratio));
  dl->AddCircleFilled(to_px(g.e, g.edot), 5.0f, dot);
  dl->AddCircle(to_px(g.e, g.edot), 6.0f, IM_COL32(255, 255, 255, 255));
  char buf[64];
  std::snprintf(buf, sizeof buf, "e [m]  +-%.3f", sx);
  dl->AddText(ImVec2(c.x + hx - ImGui::CalcTextSize(buf).x, c.y + 2), IM_COL32(180, 180, 180, 255), buf);
  std::snprintf(buf, sizeof buf, "e_dot [m/s]  +-%.3f", sy);
  dl->AddText(ImVec2(c.x + 4, c.y - hy), IM_COL32(180, 180, 180, 255), buf);
  dl->AddText(ImVec2(c.x - hx + 2, c.y + hy - 16), IM_COL32(80, 230, 140, 255),
              poly ? "invariant polygon (offline NLP)" : "V <= Gamma");
  ImGui::TextWrapped(poly
                         ? "Delta_term = kappa (1 - V): V the squared gauge of the state in the invariant polygon; the "
                           "nearer the dot to its edge, the slower v may move."
                         : "Delta_term = kappa (Gamma - V)/Gamma: the nearer the dot to the ellipse, the slower v may "
                           "move.");
  ImGui::End();
}

}  // namespace derg::gui::panels
