// Drawing helpers shared by the GUI's panels.
#include "ui/gui/panel_util.h"

#include "core/world/room.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace derg::gui::panels {

ImU32 col(const scene::Color& c, float alpha) {
  return ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, c.a * alpha));
}

extern const ImU32 kTermColors[governor::kDsmCount + 1];
const ImU32 kTermColors[governor::kDsmCount + 1] = {
    IM_COL32(255, 160, 60, 255),   // thrust
    IM_COL32(90, 170, 255, 255),   // walls
    IM_COL32(190, 120, 255, 255),  // obstacles
    IM_COL32(255, 90, 120, 255),   // agents
    IM_COL32(120, 230, 160, 255),  // own set
    IM_COL32(230, 230, 120, 255),  // terminal
    IM_COL32(160, 160, 160, 255),  // stale
    IM_COL32(255, 255, 255, 255),  // Δ
};

std::string active_name(const sim::SimConfig& cfg, const sim::AgentRecord& r, bool governor_on) {
  if (!governor_on) return "governor off";
  const auto& g = r.gov;
  if (g.active < 0 || g.active >= governor::kDsmCount) return "free";
  std::string s = governor::kDsmNames[static_cast<std::size_t>(g.active)];
  if (g.active == governor::kDsmWalls && g.active_plane >= 0 && g.active_plane < 6)
    s += std::string(" (") + world::Room::kPlaneNames[static_cast<std::size_t>(g.active_plane)] + ")";
  if (g.active == governor::kDsmAgents && g.active_neighbour >= 0 &&
      g.active_neighbour < static_cast<int>(cfg.agents.size())) {
    const auto& nm = cfg.agents[static_cast<std::size_t>(g.active_neighbour)].name;
    s += " (";
    if (nm.empty()) s += '#' + std::to_string(g.active_neighbour);
    else s += nm;
    s += ')';
  }
  return s;
}

std::string agent_name(const sim::SimConfig& cfg, int i) {
  const auto& n = cfg.agents[static_cast<std::size_t>(i)].name;
  if (!n.empty()) return n;
  std::string s(1, '#');
  s += std::to_string(i);
  return s;
}

bool bar(const char* id, float frac, ImU32 fill, const char* text, float width, bool highlight) {
  const float h = ImGui::GetTextLineHeight() + 4.0f;
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const bool clicked = ImGui::InvisibleButton(id, ImVec2(width, h));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p, ImVec2(p.x + width, p.y + h), IM_COL32(40, 44, 52, 255), 3.0f);
  const float f = std::clamp(frac, 0.0f, 1.0f);
  if (f > 0.0f) dl->AddRectFilled(p, ImVec2(p.x + width * f, p.y + h), fill, 3.0f);
  if (highlight) dl->AddRect(p, ImVec2(p.x + width, p.y + h), IM_COL32(255, 255, 255, 255), 3.0f, 0, 1.5f);
  dl->AddText(ImVec2(p.x + 5.0f, p.y + 2.0f), IM_COL32(255, 255, 255, 255), text);
  return clicked;
}

void multi_plot(const char* id, const std::vector<Series>& series, float ymin, float ymax, float height,
                const char* unit, double t0, double t1) {
  const float width = ImGui::GetContentRegionAvail().x;
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton(id, ImVec2(width, height));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float left = 42.0f;
  const ImVec2 a(p.x + left, p.y + 2.0f), b(p.x + width - 4.0f, p.y + height - 14.0f);
  dl->AddRectFilled(a, b, IM_COL32(25, 27, 32, 255));
  auto ypx = [&](float v) { return b.y - (std::clamp(v, ymin, ymax) - ymin) / (ymax - ymin) * (b.y - a.y); };
  // Grid: 4 divisions, zero line brighter.
  for (int k = 0; k <= 4; ++k) {
    const float v = ymin + (ymax - ymin) * static_cast<float>(k) / 4.0f;
    const float y = ypx(v);
    dl->AddLine(ImVec2(a.x, y), ImVec2(b.x, y), IM_COL32(60, 64, 72, 255));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    dl->AddText(ImVec2(p.x, y - 7.0f), IM_COL32(170, 170, 170, 255), buf);
  }
  if (ymin < 0.0f && ymax > 0.0f)
    dl->AddLine(ImVec2(a.x, ypx(0.0f)), ImVec2(b.x, ypx(0.0f)), IM_COL32(200, 80, 80, 200), 1.5f);
  for (const Series& s : series) {
    const std::size_t n = s.y.size();
    if (n < 2) continue;
    // NaN samples (no value) split the line.
    std::vector<ImVec2> pts;
    pts.reserve(n);
    auto flush = [&]() {
      if (pts.size() > 1) dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), s.color, 0, 1.6f);
      pts.clear();
    };
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isnan(s.y[i])) {
        flush();
        continue;
      }
      pts.push_back(ImVec2(a.x + (b.x - a.x) * static_cast<float>(i) / static_cast<float>(n - 1), ypx(s.y[i])));
    }
    flush();
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.1f s", t0);
  dl->AddText(ImVec2(a.x, b.y + 1.0f), IM_COL32(170, 170, 170, 255), buf);
  std::snprintf(buf, sizeof buf, "%.1f s  [%s]", t1, unit);
  const float tw = ImGui::CalcTextSize(buf).x;
  dl->AddText(ImVec2(b.x - tw, b.y + 1.0f), IM_COL32(170, 170, 170, 255), buf);
  // Legend.
  float x = a.x + 4.0f;
  for (const Series& s : series) {
    dl->AddRectFilled(ImVec2(x, a.y + 5.0f), ImVec2(x + 8.0f, a.y + 13.0f), s.color);
    dl->AddText(ImVec2(x + 11.0f, a.y + 1.0f), IM_COL32(220, 220, 220, 255), s.name);
    x += 18.0f + ImGui::CalcTextSize(s.name).x;
  }
}

void place(float x, float y, float w, float h) {
  ImGui::SetNextWindowPos(ImVec2(x, y), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(w, h), ImGuiCond_FirstUseEver);
}

std::string font_safe(std::string_view in) {
  // Code points beyond U+00FF that the descriptors and messages use, and their spelling.
  static constexpr std::pair<char32_t, const char*> kNames[] = {
      {U'α', "alpha"}, {U'β', "beta"},  {U'γ', "gamma"}, {U'δ', "delta"},  {U'ε', "eps"},   {U'ζ', "zeta"},
      {U'η', "eta"},   {U'θ', "theta"}, {U'κ', "kappa"}, {U'λ', "lambda"}, {U'μ', "mu"},    {U'ν', "nu"},
      {U'ξ', "xi"},    {U'π', "pi"},    {U'ρ', "rho"},   {U'σ', "sigma"},  {U'τ', "tau"},   {U'φ', "phi"},
      {U'χ', "chi"},   {U'ψ', "psi"},   {U'ω', "omega"}, {U'Γ', "Gamma"},  {U'Δ', "Delta"}, {U'Σ', "Sigma"},
      {U'Φ', "Phi"},   {U'Ω', "Omega"}, {U'≤', "<="},    {U'≥', ">="},     {U'≈', "~"},     {U'−', "-"},
      {U'–', "-"},     {U'—', "-"},     {U'‖', "|"},     {U'⊥', "perp"},   {U'→', "->"},    {U'∞', "inf"},
      {U'√', "sqrt"},  {U'⁻', "^-"},    {U'∈', " in "},  {U'…', "..."},
  };
  std::string out;
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size();) {
    const auto b = static_cast<unsigned char>(in[i]);
    int len = b < 0x80 ? 1 : (b >> 5) == 0x6 ? 2 : (b >> 4) == 0xE ? 3 : (b >> 3) == 0x1E ? 4 : 1;
    if (i + static_cast<std::size_t>(len) > in.size()) len = 1;
    char32_t cp = len == 1 ? b : len == 2 ? (b & 0x1Fu) : len == 3 ? (b & 0x0Fu) : (b & 0x07u);
    for (int k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(in[i + k]) & 0x3Fu);
    if (cp <= 0xFF) {
      out.append(in.substr(i, static_cast<std::size_t>(len)));  // ASCII and Latin-1 are in the font
    } else {
      const char* name = "?";
      for (const auto& [c, n] : kNames)
        if (c == cp) name = n;
      out += name;
    }
    i += static_cast<std::size_t>(len);
  }
  return out;
}

}  // namespace derg::gui::panels
