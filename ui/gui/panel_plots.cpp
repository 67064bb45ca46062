// The Plots panel: DSM terms of the selected drone, minimum separation and clearance.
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

void plots(GuiApp& a, UiState& ui, FrameState& f) {
  if (!ui.settings.show_plots) return;
  place(static_cast<float>(f.fb_w) - 388.0f, 28, 380, 390);
  if (!ImGui::Begin("Plots", &ui.settings.show_plots)) {
    ImGui::End();
    return;
  }
  const sim::Simulation& s = a.simulation();
  const double kappa = s.config().governor.kappa;
  const double t1 = ui.plots.samples.empty() ? s.time() : ui.plots.samples.back().t;
  const double t0 = ui.plots.samples.empty() ? s.time() : ui.plots.samples.front().t;
  const int sel = ui.selection.empty() ? -1 : ui.selection.front();
  if (sel >= 0 && sel < static_cast<int>(ui.plots.dsm.size())) {
    ImGui::Text("DSM terms of %s (clipped to [-0.25, 1.25] kappa)", agent_name(s.config(), sel).c_str());
    const auto& h = ui.plots.dsm[static_cast<std::size_t>(sel)];
    std::vector<Series> ser;
    for (int k = 0; k <= governor::kDsmCount; ++k) {
      Series sr{
          {}, kTermColors[k], k == governor::kDsmCount ? "Delta" : governor::kDsmNames[static_cast<std::size_t>(k)]};
      bool active = false;
      sr.y.reserve(h.size());
      for (const auto& smp : h) {
        const float v = smp[static_cast<std::size_t>(k)];
        if (v < 0.5f * static_cast<float>(governor::kDsmInactive)) active = true;
        sr.y.push_back(v);
      }
      if (active) ser.push_back(std::move(sr));
    }
    multi_plot("dsm", ser, static_cast<float>(-0.25 * kappa), static_cast<float>(1.25 * kappa), 170.0f, "m/s", t0, t1);
  } else {
    ImGui::TextDisabled("select a drone to plot its DSM terms");
  }
  ImGui::Text("closest pair (distance - 2R) and wall clearance, m");
  char sep_txt[32] = "none in range";
  if (a.min_separation_seen() < 1e8)
    std::snprintf(sep_txt, sizeof sep_txt, "%.3f", a.min_separation_seen() - 2.0 * s.config().agent_radius);
  ImGui::TextDisabled("lowest so far: pairs %s, walls %.3f", sep_txt, a.min_clearance_seen());
  std::vector<Series> ser(2);
  ser[0] = {{}, IM_COL32(255, 120, 140, 255), "pairs"};
  ser[1] = {{}, IM_COL32(90, 170, 255, 255), "walls"};
  for (const auto& h : ui.plots.samples) {
    ser[0].y.push_back(h.min_sep >= 1e8 ? NAN : static_cast<float>(h.min_sep));
    ser[1].y.push_back(h.min_clear >= 1e8 ? NAN : static_cast<float>(h.min_clear));
  }
  if (s.num_agents() < 2) ser.erase(ser.begin());
  float ymax = 0.5f;
  for (const auto& sr : ser)
    for (float v : sr.y)
      if (!std::isnan(v)) ymax = std::max(ymax, v);
  multi_plot("sep", ser, -0.1f, std::min(ymax * 1.1f, 5.0f), 130.0f, "m", t0, t1);
  ImGui::End();
}

}  // namespace derg::gui::panels
