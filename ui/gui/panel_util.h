// Drawing helpers shared by the GUI's panels (one panel per file, ui/gui/panel_*.cpp).
#pragma once

#include "core/governor/governor_config.h"
#include "core/scene/draw_list.h"
#include "core/sim/simulation.h"

#include <imgui.h>

#include <string>
#include <string_view>
#include <vector>

namespace derg::gui::panels {

ImU32 col(const scene::Color& c, float alpha = 1.0f);
// Colour of each DSM term (governor::DsmTerm order), then Δ.
extern const ImU32 kTermColors[governor::kDsmCount + 1];
// The active constraint of one drone, named ("walls (x max)", "agents (b)", "free").
std::string active_name(const sim::SimConfig& cfg, const sim::AgentRecord& r, bool governor_on);
// The drone's name, or "#i".
std::string agent_name(const sim::SimConfig& cfg, int i);
// A horizontal bar filled to `frac` ∈ [0, 1] with text over it; returns true when clicked.
bool bar(const char* id, float frac, ImU32 fill, const char* text, float width, bool highlight);
struct Series {
  std::vector<float> y;
  ImU32 color;
  const char* name;
};
// Several series over a common x range in one frame, with y grid lines and a legend.
void multi_plot(const char* id, const std::vector<Series>& series, float ymin, float ymax, float height,
                const char* unit, double t0, double t1);
// Position and size of the next window on its first use.
void place(float x, float y, float w, float h);
// `utf8` with every character beyond Latin-1 (which the GUI's font lacks and draws as '?')
// spelled out: Greek letters by name (κ → kappa), ≤ ≥ ≈ − – ‖ ⊥ → <= >= ~ - - | perp; others '?'.
std::string font_safe(std::string_view utf8);

}  // namespace derg::gui::panels
