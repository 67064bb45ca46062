// The ImGui panels of GuiApp, one function each; the UI is a function of the app's state.
//
// [SECTION] index
//   helpers        colours, bars, multi-line plots
//   menu bar       File, Lessons, View, Help
//   controls       simulation, governor (live), teleop, files
//   safety         per-drone DSM bars naming the active constraint
//   plots          DSM terms of the selected drone, minimum separation and clearance
//   phase plane    error vs error rate along the most constraining direction, V ≤ Γ
//   lesson, help   lesson text, F1 overlay
//   status bar     time, real-time factor, mode, notices; viewport overlays
#include "core/governor/governor_settings.h"
#include "core/scene/scene_builder.h"
#include "core/world/room.h"
#include "ui/gui/gui_app.h"
#include "ui/gui/lessons.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace derg::gui {

struct Panels {
  static void menu(GuiApp& a);
  static void controls(GuiApp& a);
  static void safety(GuiApp& a);
  static void plots(GuiApp& a);
  static void phase(GuiApp& a);
  static void lesson(GuiApp& a);
  static void help(GuiApp& a);
  static void status(GuiApp& a, int w, int h);
  static void overlays(GuiApp& a);
};

namespace {

// [SECTION] helpers

ImU32 col(const scene::Color& c, float alpha = 1.0f) {
  return ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, c.a * alpha));
}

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

// A horizontal bar filled to `frac` ∈ [0, 1] with text over it; returns true when clicked.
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

struct Series {
  std::vector<float> y;
  ImU32 color;
  const char* name;
};

// Several series over a common x range in one frame, with y grid lines and a legend.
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

}  // namespace

// [SECTION] menu bar

void Panels::menu(GuiApp& a) {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open default scenario")) {
      std::string e;
      if (!a.open_scenario("", e)) a.notify(e, 6.0);
    }
    if (ImGui::MenuItem("Screenshot", "Ctrl+P")) a.screenshot_request_ = a.shot_buf_;
    if (ImGui::MenuItem(a.video_ ? "Stop video" : "Start video", "F9")) {
      if (a.video_) a.stop_video();
      else {
        std::string e;
        if (!a.start_video(a.video_buf_, a.fb_w_, a.fb_h_, e)) a.notify(e, 6.0);
      }
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Quit")) a.quit_after_frame_ = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Lessons")) {
    const auto& ls = lessons();
    for (int i = 0; i < static_cast<int>(ls.size()); ++i) {
      if (ImGui::MenuItem(ls[static_cast<std::size_t>(i)].title, nullptr, a.lesson_ == i)) {
        std::string e;
        if (!a.open_lesson(i, e)) a.notify(e, 5.0);
      }
    }
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    scene::Layers& l = a.settings_.layers;
    ImGui::MenuItem("Room", nullptr, &l.room);
    ImGui::MenuItem("Floor grid", nullptr, &l.floor_grid);
    ImGui::MenuItem("Obstacles", nullptr, &l.obstacles);
    ImGui::MenuItem("Drones (actual position)", nullptr, &l.drones);
    ImGui::MenuItem("Targets r", nullptr, &l.targets);
    ImGui::MenuItem("Applied references v", nullptr, &l.references);
    ImGui::MenuItem("Trails", nullptr, &l.trails);
    ImGui::MenuItem("Safety spheres / tubes", nullptr, &l.safety);
    ImGui::MenuItem("Predicted trajectory", nullptr, &l.prediction);
    ImGui::MenuItem("Navigation field (selected drone)", nullptr, &l.nav_field);
    ImGui::SetNextItemWidth(120.0f);
    ImGui::SliderInt("field arrows per side", &a.settings_.field_resolution, 3, 25);
    ImGui::MenuItem("Communication graph", nullptr, &l.comm_graph);
    ImGui::MenuItem("Labels (up to 30 drones)", nullptr, &l.labels);
    ImGui::MenuItem("HUD in the 3-D view", nullptr, &l.hud);
    ImGui::Separator();
    ImGui::MenuItem("Controls", nullptr, &a.settings_.show_controls);
    ImGui::MenuItem("Safety margins", nullptr, &a.settings_.show_safety);
    ImGui::MenuItem("Plots", nullptr, &a.settings_.show_plots);
    ImGui::MenuItem("Phase plane", nullptr, &a.settings_.show_phase);
    ImGui::MenuItem("Lesson", nullptr, &a.settings_.show_lesson);
    ImGui::Separator();
    if (ImGui::MenuItem("Camera: default", "0")) a.set_camera_preset(0, a.fb_w_, a.fb_h_);
    if (ImGui::MenuItem("Camera: top", "1")) a.set_camera_preset(1, a.fb_w_, a.fb_h_);
    if (ImGui::MenuItem("Camera: front", "2")) a.set_camera_preset(2, a.fb_w_, a.fb_h_);
    if (ImGui::MenuItem("Camera: side", "3")) a.set_camera_preset(3, a.fb_w_, a.fb_h_);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::MenuItem("Controls overlay", "F1", &a.settings_.show_help);
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

// [SECTION] controls

void Panels::controls(GuiApp& a) {
  if (!a.settings_.show_controls) return;
  place(8, 28, 300, 470);
  if (!ImGui::Begin("Controls", &a.settings_.show_controls)) {
    ImGui::End();
    return;
  }
  sim::Simulation& s = a.simulation();
  // Simulation.
  if (ImGui::CollapsingHeader("Simulation", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::Text("%s  (%d drones)", a.scenario_.name.c_str(), s.num_agents());
    ImGui::Text("t = %.2f s   real-time factor %.2fx", s.time(), a.rtf_);
    if (ImGui::Button(a.paused_ ? "Run (Space)" : "Pause (Space)")) a.paused_ = !a.paused_;
    ImGui::SameLine();
    if (ImGui::Button("Step (Right)")) {
      a.paused_ = true;
      ++a.step_requests_;
    }
    ImGui::SameLine();
    if (ImGui::Button("Reset")) a.reset();
    float sp = static_cast<float>(std::log2(a.settings_.speed));
    char lbl[32];
    std::snprintf(lbl, sizeof lbl, "speed %.3gx", a.settings_.speed);
    if (ImGui::SliderFloat("##speed", &sp, -4.0f, 4.0f, lbl))
      a.settings_.speed = std::pow(2.0, std::round(sp * 2.0) / 2.0);
    ImGui::SameLine();
    ImGui::TextDisabled("(+/-)");
  }
  // Teleop.
  if (ImGui::CollapsingHeader("Teleop", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (a.selection_.empty()) ImGui::TextDisabled("no drone selected (click one, Tab cycles)");
    else if (a.selection_.size() == 1) {
      const int i = a.selection_.front();
      const Vec3 r = s.targets()[static_cast<std::size_t>(i)];
      const Vec3 p = s.states()[static_cast<std::size_t>(i)].p;
      ImGui::Text("%s  target (%.2f, %.2f, %.2f) m", agent_name(s.config(), i).c_str(), r.x(), r.y(), r.z());
      ImGui::Text("      position (%.2f, %.2f, %.2f) m", p.x(), p.y(), p.z());
    } else {
      ImGui::Text("%zu drones selected (the group keeps its shape)", a.selection_.size());
    }
    if (ImGui::Button("Take off all")) a.take_off_all();
    ImGui::SameLine();
    if (ImGui::Button("Land all")) a.land_all();
    ImGui::SameLine();
    ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.7f, 0.12f, 0.1f, 1.0f));
    if (a.estop_) {
      if (ImGui::Button("Release stop")) a.estop_ = false;
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("Unlocks teleop; the motors stay off until Take off.");
    } else if (ImGui::Button("STOP")) {
      a.emergency_stop();
    }
    if (!a.estop_ && ImGui::IsItemHovered()) ImGui::SetTooltip("Emergency stop: motors off at once, the drones fall.");
    ImGui::PopStyleColor();
    if (a.intent_.take_off_progress > 0)
      ImGui::ProgressBar(static_cast<float>(a.intent_.take_off_progress), ImVec2(-1, 0), "take off: keep holding");
    if (a.intent_.land_progress > 0)
      ImGui::ProgressBar(static_cast<float>(a.intent_.land_progress), ImVec2(-1, 0), "land: keep holding");
    if (a.intent_.emergency_armed) ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "press STOP once more to confirm");
    bool script_on = a.play_script();
    if (ImGui::Checkbox("scenario's scripted targets", &script_on)) a.set_play_script(script_on);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "Off: the scenario's waypoints stop overriding your targets\n"
          "(recorded: `derg run --inputs` replays it the same way).");
  }
  // Governor, switched live.
  if (ImGui::CollapsingHeader("Governor", ImGuiTreeNodeFlags_DefaultOpen)) {
    bool on = s.config().use_governor;
    if (ImGui::Checkbox("governor on (G)", &on)) a.set_governor(s.config().governor, on);
    if (!on) {
      ImGui::SameLine();
      ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.3f, 1.0f), "DIRECT MODE");
    }
    if (!ImGui::IsAnyItemActive()) a.gov_edit_ = s.config().governor;
    governor::GovernorConfig& g = a.gov_edit_;
    bool apply = false;
    int dsm = static_cast<int>(g.dsm);
    if (ImGui::Combo("DSM", &dsm, "Lyapunov\0Optimal Lyapunov\0Trajectory\0")) {
      g.dsm = static_cast<governor::DsmType>(dsm);
      apply = true;
    }
    int pr = static_cast<int>(g.protocol);
    if (ImGui::Combo("protocol", &pr, "Spheres\0Tubes\0")) {
      g.protocol = static_cast<governor::Protocol>(pr);
      apply = true;
    }
    // One slider per setting that has one (governor_settings.h), inside its valid range and
    // its cross-field rule; applied on release.
    for (const governor::Setting& st : governor::kSettings) {
      if (!st.slider.format) continue;
      double lo = st.slider.lo, hi = st.slider.hi;
      if (st.bound == governor::SettingBound::BelowSetting) {
        const governor::Setting& above =
            governor::kSettings[static_cast<std::size_t>(governor::setting_index(st.below))];
        hi = std::max(lo + 0.001, above.get(g) - 0.01);
      }
      for (const governor::Setting& o : governor::kSettings)
        if (o.bound == governor::SettingBound::BelowSetting && std::string_view(o.below) == st.name)
          lo = o.get(g) + 0.01;
      float f = static_cast<float>(st.get(g));
      if (ImGui::SliderFloat(st.slider.label ? st.slider.label : st.name, &f, static_cast<float>(lo),
                             static_cast<float>(hi), st.slider.format, ImGuiSliderFlags_AlwaysClamp))
        st.set(g, f);
      if (ImGui::IsItemDeactivatedAfterEdit()) apply = true;
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("%s: %s, %s %s", st.name, st.meaning, st.unit, governor::valid_text(st).c_str());
    }
    if (apply) {
      // Applied and recorded one setting at a time (replayed the same way by derg run --inputs).
      a.set_governor(g, s.config().use_governor);
      a.gov_edit_ = s.config().governor;
    }
  }
  // Files.
  if (ImGui::CollapsingHeader("Files")) {
    ImGui::InputText("scenario", a.path_buf_, sizeof a.path_buf_);
    if (ImGui::Button("Open")) {
      std::string e;
      a.notify(a.open_scenario(a.path_buf_, e) ? std::string("opened ") + a.path_buf_ : e, 6.0);
    }
    ImGui::SameLine();
    if (ImGui::Button("Save")) {
      std::string e;
      a.notify(a.save_scenario(a.path_buf_, e) ? std::string("saved ") + a.path_buf_ : e, 6.0);
    }
    ImGui::InputText("inputs", a.inputs_buf_, sizeof a.inputs_buf_);
    if (ImGui::Button("Save recorded inputs")) {
      std::string e;
      a.notify(a.save_inputs(a.inputs_buf_, e)
                   ? std::to_string(a.recorded_inputs().size()) + " commands saved to " + a.inputs_buf_ +
                         " (replay: derg run SCENARIO --inputs " + a.inputs_buf_ + ")"
                   : e,
               8.0);
    }
    ImGui::SameLine();
    ImGui::Text("%zu recorded", a.recorded_inputs().size());
    ImGui::InputText("screenshot", a.shot_buf_, sizeof a.shot_buf_);
    ImGui::InputText("video", a.video_buf_, sizeof a.video_buf_);
    if (ImGui::Button(a.video_ ? "Stop video (F9)" : "Start video (F9)")) {
      if (a.video_) a.stop_video();
      else {
        std::string e;
        if (!a.start_video(a.video_buf_, a.fb_w_, a.fb_h_, e)) a.notify(e, 6.0);
      }
    }
  }
  ImGui::End();
}

// [SECTION] safety

void Panels::safety(GuiApp& a) {
  if (!a.settings_.show_safety) return;
  place(8, 506, 300, std::max(200.0f, static_cast<float>(a.fb_h_) - 540.0f));
  if (!ImGui::Begin("Safety margins", &a.settings_.show_safety)) {
    ImGui::End();
    return;
  }
  const sim::Simulation& s = a.shown();
  const sim::StepRecord rec = scene::current_record(s);
  const double kappa = s.config().governor.kappa;
  const bool on = s.config().use_governor;
  ImGui::TextDisabled("bar: Delta / kappa (speed allowed to v); text: active constraint");
  const float w = ImGui::GetContentRegionAvail().x;
  // Selected drone's terms first.
  if (!on) {
    ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.3f, 1.0f), "governor off: direct mode, nothing keeps the drones safe");
    ImGui::Separator();
  } else if (!a.selection_.empty() && a.selection_.front() < static_cast<int>(rec.agents.size()) &&
             s.mode(a.selection_.front()) == sim::FlightMode::Disarmed) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.75f, 0.3f, 1.0f));
    ImGui::TextWrapped("%s: motors off (landed or stopped); Take off to fly again",
                       agent_name(s.config(), a.selection_.front()).c_str());
    ImGui::PopStyleColor();
    ImGui::Separator();
  } else if (!a.selection_.empty() && a.selection_.front() < static_cast<int>(rec.agents.size())) {
    const int i = a.selection_.front();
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
      } else {
        const char* mode_txt = fm == sim::FlightMode::Landing ? "  [landing]" : ar.stalled ? "  [stalled]" : "";
        std::snprintf(txt, sizeof txt, "%-5s %5.2f  %s%s%s", agent_name(s.config(), i).c_str(), on ? ar.gov.delta : 0.0,
                      active_name(s.config(), ar, on).c_str(), mode_txt, ar.violation ? "  VIOLATION" : "");
      }
      const bool sel = std::binary_search(a.selection_.begin(), a.selection_.end(), i);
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

// [SECTION] plots

void Panels::plots(GuiApp& a) {
  if (!a.settings_.show_plots) return;
  place(static_cast<float>(a.fb_w_) - 388.0f, 28, 380, 390);
  if (!ImGui::Begin("Plots", &a.settings_.show_plots)) {
    ImGui::End();
    return;
  }
  const sim::Simulation& s = a.simulation();
  const double kappa = s.config().governor.kappa;
  const double t1 = a.hist_.empty() ? s.time() : a.hist_.back().t;
  const double t0 = a.hist_.empty() ? s.time() : a.hist_.front().t;
  const int sel = a.selection_.empty() ? -1 : a.selection_.front();
  if (sel >= 0 && sel < static_cast<int>(a.hist_dsm_.size())) {
    ImGui::Text("DSM terms of %s (clipped to [-0.25, 1.25] kappa)", agent_name(s.config(), sel).c_str());
    const auto& h = a.hist_dsm_[static_cast<std::size_t>(sel)];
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
  for (const auto& h : a.hist_) {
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

// [SECTION] phase plane

void Panels::phase(GuiApp& a) {
  if (!a.settings_.show_phase) return;
  place(static_cast<float>(a.fb_w_) - 388.0f, 426, 380, 330);
  if (!ImGui::Begin("Phase plane", &a.settings_.show_phase)) {
    ImGui::End();
    return;
  }
  const sim::Simulation& s = a.shown();
  const int sel = a.selection_.empty() ? -1 : a.selection_.front();
  const sim::StepRecord rec = scene::current_record(s);
  if (sel < 0 || sel >= static_cast<int>(rec.agents.size())) {
    ImGui::TextDisabled("select a drone");
    ImGui::End();
    return;
  }
  const auto& g = rec.agents[static_cast<std::size_t>(sel)].gov;
  if (!s.config().use_governor || g.phase_term < 0) {
    ImGui::TextDisabled(!s.config().use_governor                   ? "governor off: no level set"
                        : s.mode(sel) == sim::FlightMode::Disarmed ? "motors off: no governor, no level set"
                                                                   : "no level set evaluated yet");
    ImGui::End();
    return;
  }
  // Level set {x : xᵀ P x ≤ Γ} of the term along `phase_dir` (docs/theory.md §3.1/3.2).
  const double p00 = g.phase_P[0], p01 = 0.5 * (g.phase_P[1] + g.phase_P[2]), p11 = g.phase_P[3];
  const double det = p00 * p11 - p01 * p01;
  const double Gam = std::max(g.Gamma, 0.0);
  ImGui::Text("%s: e = (p - v).n, e_dot = p_dot.n; term: %s", agent_name(s.config(), sel).c_str(),
              governor::kDsmNames[static_cast<std::size_t>(std::clamp(g.phase_term, 0, governor::kDsmCount - 1))]);
  ImGui::Text("n = (%.2f, %.2f, %.2f)   V = %.4f   Gamma = %.4f   V/Gamma = %.2f", g.phase_dir.x(), g.phase_dir.y(),
              g.phase_dir.z(), g.V, Gam, Gam > 0 ? g.V / Gam : 0.0);
  if (!(det > 0.0 && p00 > 0.0)) {
    ImGui::TextDisabled("P not positive definite");
    ImGui::End();
    return;
  }
  // Extents of the ellipse: |e| ≤ √(Γ (P⁻¹)₀₀), |ė| ≤ √(Γ (P⁻¹)₁₁).
  const double ex = std::sqrt(Gam * p11 / det), ey = std::sqrt(Gam * p00 / det);
  double sx = std::max({ex, std::abs(g.phase_e), 0.02}) * 1.3;
  double sy = std::max({ey, std::abs(g.phase_edot), 0.02}) * 1.3;
  for (const auto& q : a.phase_trail_) {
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
  // Ellipse boundary xᵀPx = Γ: x = √Γ L⁻ᵀ u with P = L Lᵀ (Cholesky), u on the unit circle.
  const double l00 = std::sqrt(p00), l10 = p01 / l00, l11 = std::sqrt(std::max(p11 - l10 * l10, 1e-300));
  std::vector<ImVec2> pts;
  for (int k = 0; k < 96; ++k) {
    const double th = 2.0 * M_PI * k / 96.0;
    const double u0 = std::cos(th), u1 = std::sin(th);
    // Solve Lᵀ x = u: x1 = u1/l11, x0 = (u0 − l10 x1)/l00.
    const double x1 = u1 / l11, x0 = (u0 - l10 * x1) / l00;
    pts.push_back(to_px(std::sqrt(Gam) * x0, std::sqrt(Gam) * x1));
  }
  dl->AddConvexPolyFilled(pts.data(), static_cast<int>(pts.size()), IM_COL32(60, 200, 120, 50));
  dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), IM_COL32(80, 230, 140, 255), ImDrawFlags_Closed, 2.0f);
  // Recent states and the current one, coloured by V/Γ.
  std::vector<ImVec2> tr;
  for (const auto& q : a.phase_trail_) tr.push_back(to_px(q[0], q[1]));
  if (tr.size() > 1) dl->AddPolyline(tr.data(), static_cast<int>(tr.size()), IM_COL32(200, 200, 255, 140), 0, 1.5f);
  const double ratio = Gam > 0 ? g.V / Gam : 1.0;
  const ImU32 dot = col(scene::margin_color(1.0 - ratio));
  dl->AddCircleFilled(to_px(g.phase_e, g.phase_edot), 5.0f, dot);
  dl->AddCircle(to_px(g.phase_e, g.phase_edot), 6.0f, IM_COL32(255, 255, 255, 255));
  char buf[64];
  std::snprintf(buf, sizeof buf, "e [m]  +-%.3f", sx);
  dl->AddText(ImVec2(c.x + hx - ImGui::CalcTextSize(buf).x, c.y + 2), IM_COL32(180, 180, 180, 255), buf);
  std::snprintf(buf, sizeof buf, "e_dot [m/s]  +-%.3f", sy);
  dl->AddText(ImVec2(c.x + 4, c.y - hy), IM_COL32(180, 180, 180, 255), buf);
  dl->AddText(ImVec2(c.x - hx + 2, c.y + hy - 16), IM_COL32(80, 230, 140, 255), "V <= Gamma");
  ImGui::TextWrapped("Delta_term = kappa (Gamma - V)/Gamma: the nearer the dot to the ellipse, the slower v may move.");
  ImGui::End();
}

// [SECTION] lesson, help

void Panels::lesson(GuiApp& a) {
  if (a.lesson_ < 0 || !a.settings_.show_lesson) return;
  const Lesson& l = lessons()[static_cast<std::size_t>(a.lesson_)];
  if (a.dsm_compare_) {
    // Below the three views, centred.
    const float w = static_cast<float>(a.fb_w_), h = static_cast<float>(a.fb_h_);
    ImGui::SetNextWindowPos(ImVec2(0.5f * w, h - 34.0f), ImGuiCond_Appearing, ImVec2(0.5f, 1.0f));
    ImGui::SetNextWindowSize(ImVec2(std::min(760.0f, w - 20.0f), 190.0f), ImGuiCond_Appearing);
  } else {
    place(318, 28, 430, 250);
  }
  if (!ImGui::Begin("Lesson", &a.settings_.show_lesson)) {
    ImGui::End();
    return;
  }
  ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "%s", l.title);
  ImGui::Separator();
  ImGui::TextWrapped("%s", l.text);
  if (a.dsm_compare_) {
    ImGui::Separator();
    if (ImGui::Button(a.paused_ ? "Run (Space)" : "Pause (Space)")) a.paused_ = !a.paused_;
    ImGui::SameLine();
    if (ImGui::Button("Reset (Backspace)")) a.reset();
    ImGui::SameLine();
    ImGui::Text("t = %.2f s", a.simulation().time());
  }
  ImGui::End();
}

void Panels::help(GuiApp& a) {
  if (!a.settings_.show_help) return;
  const ImVec2 c(static_cast<float>(a.fb_w_) * 0.5f, static_cast<float>(a.fb_h_) * 0.5f);
  ImGui::SetNextWindowPos(c, ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.94f);
  if (!ImGui::Begin("Help (F1)", &a.settings_.show_help,
                    ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return;
  }
  static const char* const rows[][2] = {
      {"Mouse", ""},
      {"  left click", "select a drone (Shift/Ctrl: add or remove)"},
      {"  left drag on a drone/target", "move its target on the horizontal plane (the selected group keeps its shape)"},
      {"  Shift + left drag", "change the target's altitude"},
      {"  wheel while dragging", "change the altitude"},
      {"  left drag on empty space", "box-select (Shift: add)"},
      {"  right drag", "orbit the camera"},
      {"  middle drag / Shift + right drag", "pan"},
      {"  wheel", "zoom"},
      {"Keyboard", ""},
      {"  W/S, A/D, R/F", "move the selected targets forward/back, left/right, up/down (Shift: faster)"},
      {"  Tab / Shift+Tab", "next / previous drone"},
      {"  T (hold 1 s)", "take off all (motors on again after a landing or a stop)"},
      {"  L (hold 1 s)", "land all: down to the floor, motors off at touch-down"},
      {"  X X (press twice)", "emergency stop: motors off, drones fall; again: unlock teleop"},
      {"  Space", "pause / run (on the timeline: resume from the instant shown)"},
      {"  Right", "single step (pauses); on the timeline: one frame forward"},
      {"  Left", "timeline: one frame back (pauses; every layer as it was)"},
      {"  Home / End", "timeline: oldest / newest instant kept"},
      {"  + / -", "speed x2 / x0.5"},
      {"  Backspace", "reset"},
      {"  G", "governor on / off (direct mode)"},
      {"  0 / 1 / 2 / 3", "camera: default / top / front / side"},
      {"  Esc / Ctrl+A", "clear selection / select all"},
      {"  Ctrl+P", "screenshot (PNG)"},
      {"  F9", "start / stop video (ffmpeg)"},
      {"  F1", "this help"},
      {"Gamepad (assets/gamepad.yaml, remappable)", ""},
      {"  left stick", "move the selected targets horizontally (camera-relative)"},
      {"  right stick up/down", "altitude"},
      {"  RB / LB", "next / previous drone"},
      {"  Start (hold 1 s) / Back (hold 1 s)", "take off / land all"},
      {"  B B (press twice)", "emergency stop (motors off) / unlock"},
  };
  if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) {
    for (const auto& r : rows) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      if (r[1][0] == '\0') ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "%s", r[0]);
      else ImGui::TextUnformatted(r[0]);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(r[1]);
    }
    ImGui::EndTable();
  }
  const auto& m = a.operator_.mapping();
  ImGui::TextDisabled("gamepad mapping: %s", m.source.empty() ? "built-in defaults" : m.source.c_str());
  ImGui::End();
}

// [SECTION] status bar and viewport overlays

void Panels::status(GuiApp& a, int w, int h) {
  const float bh = ImGui::GetFrameHeight() + 6.0f;
  ImGui::SetNextWindowPos(ImVec2(0, static_cast<float>(h) - bh));
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(w), bh));
  ImGui::SetNextWindowBgAlpha(0.8f);
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus);
  const sim::Simulation& s = a.shown();
  const auto& g = s.config().governor;
  ImGui::Text("t %.2f s | RTF %.2fx (speed %.3gx)%s |", s.time(), a.rtf_, a.settings_.speed,
              a.paused_ ? " PAUSED" : "");
  ImGui::SameLine();
  if (s.config().use_governor)
    ImGui::TextColored(ImVec4(0.5f, 0.9f, 0.6f, 1), "governor ON (%s, %s)",
                       governor::kDsmTypeNames[static_cast<int>(g.dsm)],
                       governor::kProtocolNames[static_cast<int>(g.protocol)]);
  else ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "governor OFF");
  ImGui::SameLine();
  const std::uint64_t viol = s.violation_count();
  if (viol) ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "| violations %llu", static_cast<unsigned long long>(viol));
  else ImGui::Text("| violations 0");
  ImGui::SameLine();
  ImGui::Text("| frame %.1f ms |", a.times_.avg_frame_ms);
  ImGui::SameLine();
  if (a.last_pad_.present) ImGui::Text("gamepad: %s", a.last_pad_.name.c_str());
  else ImGui::TextDisabled("no gamepad found: mouse and keyboard work (F1)");
  if (a.estop_) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "| EMERGENCY STOP");
  }
  int off = 0, landing = 0;
  for (int i = 0; i < s.num_agents(); ++i) {
    off += s.mode(i) == sim::FlightMode::Disarmed;
    landing += s.mode(i) == sim::FlightMode::Landing;
  }
  if (off) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1), "| motors off: %d", off);
  }
  if (landing) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1), "| landing: %d", landing);
  }
  int stalled = 0;
  for (const sim::AgentRecord& r : s.record().agents) stalled += r.stalled;
  if (stalled) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.65f, 0.2f, 1), "| stalled: %d", stalled);
  }
  if (a.video_) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "| REC");
  }
  if (a.notice_time_ > 0.0 && !a.notice_.empty()) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "| %s", a.notice_.c_str());
  }
  ImGui::End();
}

void Panels::overlays(GuiApp& a) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  if (a.dsm_compare_) {
    // The DSM comparison: a label per view with its DSM type, Δ and arrival time.
    static const char* const kLabels[] = {"Traditional Lyapunov (3.2)", "Optimally aligned Lyapunov (3.3)",
                                          "Trajectory prediction (3.5)"};
    const DsmCompare& c = *a.dsm_compare_;
    const float vw = static_cast<float>(a.fb_w_ / DsmCompare::kViews);
    const float top = ImGui::GetFrameHeight() + 4.0f;
    // The three 3-D views (GuiApp::render_scene drew them into textures; GL rows are bottom-up).
    if (a.view_tex_[0] && a.view_w_ == a.fb_w_ / DsmCompare::kViews && a.view_h_ == a.fb_h_)
      for (int k = 0; k < DsmCompare::kViews; ++k)
        dl->AddImage(
            reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(a.view_tex_[static_cast<std::size_t>(k)])),
            ImVec2(vw * static_cast<float>(k), 0.0f),
            ImVec2(vw * static_cast<float>(k + 1), static_cast<float>(a.fb_h_)), ImVec2(0.0f, 1.0f),
            ImVec2(1.0f, 0.0f));
    const int sel = a.selection_.empty() ? 0 : a.selection_.front();
    for (int k = 0; k < DsmCompare::kViews; ++k) {
      const sim::Simulation& s = c.sim(k);
      const float x0 = vw * static_cast<float>(k);
      if (k > 0)
        dl->AddRectFilled(ImVec2(x0 - 1.0f, 0), ImVec2(x0 + 1.0f, static_cast<float>(a.fb_h_)),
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
  if (a.mouse_.box_selecting()) {
    double x0, y0, x1, y1;
    a.mouse_.box(x0, y0, x1, y1);
    dl->AddRectFilled(ImVec2(static_cast<float>(x0), static_cast<float>(y0)),
                      ImVec2(static_cast<float>(x1), static_cast<float>(y1)), IM_COL32(100, 160, 255, 40));
    dl->AddRect(ImVec2(static_cast<float>(x0), static_cast<float>(y0)),
                ImVec2(static_cast<float>(x1), static_cast<float>(y1)), IM_COL32(120, 180, 255, 220));
  }
  const ImVec2 m = ImGui::GetIO().MousePos;
  if (a.mouse_.dragging()) {
    const Vec3 p = a.mouse_.drag_anchor();
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s (%.2f, %.2f, %.2f) m", a.mouse_.altitude_mode() ? "altitude" : "target", p.x(),
                  p.y(), p.z());
    dl->AddText(ImVec2(m.x + 16, m.y + 8), IM_COL32(255, 240, 120, 255), buf);
  } else if (a.mouse_.hover() >= 0 && !ImGui::GetIO().WantCaptureMouse) {
    const std::string nm = agent_name(a.simulation().config(), a.mouse_.hover());
    dl->AddText(ImVec2(m.x + 16, m.y + 8), IM_COL32(200, 230, 255, 255), nm.c_str());
  }
}

void GuiApp::draw_panels(int w, int h) {
  Panels::menu(*this);
  Panels::controls(*this);
  Panels::safety(*this);
  Panels::plots(*this);
  Panels::phase(*this);
  Panels::lesson(*this);
  Panels::help(*this);
  draw_timeline(w, h);  // panel_timeline.cpp
  Panels::status(*this, w, h);
  Panels::overlays(*this);
}

}  // namespace derg::gui
