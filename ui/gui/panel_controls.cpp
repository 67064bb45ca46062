// The Controls panel: simulation, governor (live), teleop, files.
#include "ui/gui/panels.h"

#include "core/governor/conditions.h"
#include "core/governor/governor_settings.h"
#include "core/scenario/inputs.h"
#include "ui/gui/panel_util.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace derg::gui::panels {

void controls(GuiApp& a, UiState& ui, FrameState& f) {
  if (!ui.settings.show_controls) return;
  place(8, 28, 300, 470);
  if (!ImGui::Begin("Controls", &ui.settings.show_controls)) {
    ImGui::End();
    return;
  }
  sim::Simulation& s = a.simulation();
  // Simulation.
  if (ImGui::CollapsingHeader("Simulation", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::Text("%s  (%d drones)", a.scenario().name.c_str(), s.num_agents());
    ImGui::Text("t = %.2f s   real-time factor %.2fx", s.time(), a.real_time_factor());
    if (ImGui::Button(a.paused() ? "Run (Space)" : "Pause (Space)")) a.set_paused(!a.paused());
    ImGui::SameLine();
    if (ImGui::Button("Step (Right)")) {
      a.set_paused(true);
      ++f.step_requests;
    }
    ImGui::SameLine();
    if (ImGui::Button("Reset")) a.reset();
    float sp = static_cast<float>(std::log2(ui.settings.speed));
    char lbl[32];
    std::snprintf(lbl, sizeof lbl, "speed %.3gx", ui.settings.speed);
    if (ImGui::SliderFloat("##speed", &sp, -4.0f, 4.0f, lbl))
      ui.settings.speed = std::pow(2.0, std::round(sp * 2.0) / 2.0);
    ImGui::SameLine();
    ImGui::TextDisabled("(+/-)");
  }
  // Teleop.
  if (ImGui::CollapsingHeader("Teleop", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ui.selection.empty()) ImGui::TextDisabled("no drone selected (click one, Tab cycles)");
    else if (ui.selection.size() == 1) {
      const int i = ui.selection.front();
      const Vec3 r = s.targets()[static_cast<std::size_t>(i)];
      const Vec3 p = s.states()[static_cast<std::size_t>(i)].p;
      ImGui::Text("%s  target (%.2f, %.2f, %.2f) m", agent_name(s.config(), i).c_str(), r.x(), r.y(), r.z());
      ImGui::Text("      position (%.2f, %.2f, %.2f) m", p.x(), p.y(), p.z());
      // Taken out of the governor (docs/theory.md §15): the others keep out of where it can go.
      bool hand = s.hand_flown(i);
      const sim::HandFlown& hb = s.config().agents[static_cast<std::size_t>(i)].hand_flown;
      if (ImGui::Checkbox("fly by hand (outside the governor)", &hand)) a.command(scenario::hand_command(0.0, i, hand));
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip(
            "Its reference follows the target directly, limited to %.2f m/s and %.2f m/s^2;\n"
            "it sends no message and the others keep out of every place it can reach in %.2f s.\n"
            "Untick to give it back to the governor (it restarts where it is).",
            hb.max_speed, hb.max_accel, s.config().mover_horizon);
      if (hand) ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.2f, 1.0f), "flown by hand: %.2f m/s at most", hb.max_speed);
    } else {
      ImGui::Text("%zu drones selected (the group keeps its shape)", ui.selection.size());
    }
    if (ImGui::Button("Take off all")) a.take_off_all();
    ImGui::SameLine();
    if (ImGui::Button("Land all")) a.land_all();
    ImGui::SameLine();
    ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.7f, 0.12f, 0.1f, 1.0f));
    if (a.estopped()) {
      if (ImGui::Button("Release stop")) a.release_stop();
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("Unlocks teleop; the motors stay off until Take off.");
    } else if (ImGui::Button("STOP")) {
      a.emergency_stop();
    }
    if (!a.estopped() && ImGui::IsItemHovered())
      ImGui::SetTooltip("Emergency stop: motors off at once, the drones fall.");
    ImGui::PopStyleColor();
    if (a.intent().take_off_progress > 0)
      ImGui::ProgressBar(static_cast<float>(a.intent().take_off_progress), ImVec2(-1, 0), "take off: keep holding");
    if (a.intent().land_progress > 0)
      ImGui::ProgressBar(static_cast<float>(a.intent().land_progress), ImVec2(-1, 0), "land: keep holding");
    if (a.intent().emergency_armed) ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "press STOP once more to confirm");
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
    if (!ImGui::IsAnyItemActive()) ui.gov_edit = s.config().governor;
    governor::GovernorConfig& g = ui.gov_edit;
    bool apply = false;
    int dsm = static_cast<int>(g.dsm);
    if (ImGui::Combo("DSM", &dsm, "Lyapunov\0Optimal Lyapunov\0Trajectory\0Invariance\0")) {
      g.dsm = static_cast<governor::DsmType>(dsm);
      apply = true;
    }
    int pr = static_cast<int>(g.protocol);
    if (ImGui::Combo("protocol", &pr, "Spheres\0Tubes\0")) {
      g.protocol = static_cast<governor::Protocol>(pr);
      apply = true;
    }
    // One slider per setting that has one (governor_settings.h), inside its valid range and
    // its cross-field rule, and limited to the values make_model accepts with the other settings
    // as they are (no slider reaches a refused configuration); applied on release.
    {
      std::vector<double> key;
      for (const governor::Setting& st : governor::kSettings)
        if (st.get) key.push_back(st.get(s.config().governor));
      if (key != ui.slider_spans_for) {
        ui.slider_spans.assign(governor::kSettingCount, {0.0, 0.0});
        for (std::size_t k = 0; k < governor::kSettingCount; ++k) {
          const governor::Setting& st = governor::kSettings[k];
          if (!st.slider.format) continue;
          const double tol = 1e-3 * (st.slider.hi - st.slider.lo);
          const governor::SettingSpan sp =
              governor::accepted_span(s.config().governor, st, st.slider.lo, st.slider.hi, tol,
                                      [&](const governor::GovernorConfig& c) { return s.accepts_governor_config(c); });
          // Ends that bind are kept one tolerance inside (the slider's float rounding).
          ui.slider_spans[k] = {sp.lo > st.slider.lo ? sp.lo + tol : sp.lo, sp.hi < st.slider.hi ? sp.hi - tol : sp.hi};
        }
        ui.slider_spans_for = key;
      }
    }
    for (const governor::Setting& st : governor::kSettings) {
      if (!st.slider.format) continue;
      double lo = st.slider.lo, hi = st.slider.hi;
      const auto& span = ui.slider_spans[static_cast<std::size_t>(&st - governor::kSettings.data())];
      lo = std::max(lo, span[0]);
      hi = std::min(hi, span[1]);
      if (st.bound == governor::SettingBound::BelowSetting) {
        const governor::Setting& above =
            governor::kSettings[static_cast<std::size_t>(governor::setting_index(st.below))];
        hi = std::min(hi, std::max(lo + 0.001, above.get(g) - 0.01));
      }
      for (const governor::Setting& o : governor::kSettings)
        if (o.bound == governor::SettingBound::BelowSetting && std::string_view(o.below) == st.name)
          lo = std::max(lo, o.get(g) + 0.01);
      float f = static_cast<float>(st.get(g));
      if (ImGui::SliderFloat(st.slider.label ? st.slider.label : st.name, &f, static_cast<float>(lo),
                             static_cast<float>(hi), st.slider.format, ImGuiSliderFlags_AlwaysClamp))
        st.set(g, f);
      if (ImGui::IsItemDeactivatedAfterEdit()) apply = true;
      if (ImGui::IsItemHovered()) {
        // A span narrower than the slider's says which rules set it (the conditions make_model
        // checks, docs/robustness.md §2, §3, §5: with the model-gap cover, κ·ρ_max ≤ 2.25 m/s).
        const bool limited = span[0] > st.slider.lo || span[1] < st.slider.hi;
        const std::string tip =
            font_safe(std::string(st.name) + ": " + st.meaning + ", " + st.unit + " " + governor::valid_text(st) +
                      (limited ? "\nlimited here by the other settings: the sampled-data and inflation conditions"
                                 " and, with model_margin_auto, the model gap's measured envelope"
                                 " (docs/robustness.md)"
                               : ""));
        ImGui::SetTooltip("%s", tip.c_str());
      }
    }
    if (apply) {
      // Applied and recorded one setting at a time (replayed the same way by derg run --inputs).
      a.set_governor(g, s.config().use_governor);
      ui.gov_edit = s.config().governor;
    }
  }
  // Files.
  if (ImGui::CollapsingHeader("Files")) {
    ImGui::InputText("scenario", ui.path_buf, sizeof ui.path_buf);
    if (ImGui::Button("Open")) {
      const Error e = a.open_scenario(ui.path_buf);
      a.notify(e ? e.message : std::string("opened ") + ui.path_buf, 6.0);
    }
    ImGui::SameLine();
    if (ImGui::Button("Save")) {
      const Error e = a.save_scenario(ui.path_buf);
      a.notify(e ? e.message : std::string("saved ") + ui.path_buf, 6.0);
    }
    ImGui::InputText("inputs", ui.inputs_buf, sizeof ui.inputs_buf);
    if (ImGui::Button("Save recorded inputs")) {
      const Error e = a.save_inputs(ui.inputs_buf);
      a.notify(e ? e.message
                 : std::to_string(a.recorded_inputs().size()) + " commands saved to " + ui.inputs_buf +
                       " (replay: derg run SCENARIO --inputs " + ui.inputs_buf + ")",
               8.0);
    }
    ImGui::SameLine();
    ImGui::Text("%zu recorded", a.recorded_inputs().size());
    ImGui::InputText("screenshot", ui.shot_buf, sizeof ui.shot_buf);
    ImGui::InputText("video", ui.video_buf, sizeof ui.video_buf);
    if (ImGui::Button(a.recording() ? "Stop video (F9)" : "Start video (F9)")) {
      if (a.recording()) a.stop_video();
      else {
        if (const Error e = a.start_video(ui.video_buf, f.fb_w, f.fb_h)) a.notify(e.message, 6.0);
      }
    }
  }
  ImGui::End();
}

}  // namespace derg::gui::panels
