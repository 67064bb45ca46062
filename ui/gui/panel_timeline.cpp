// The timeline of GuiApp (docs/history.md): the slider over the session's history, stepping one
// entry forward or back, resuming from the instant shown, and its keys. While a past instant is
// shown the simulation is paused and every layer and panel draws the view simulation restored
// to it (GuiApp::shown()); an operator command resumes from it first.
#include "core/scenario/history.h"
#include "ui/gui/gui_app.h"
#include "ui/gui/timeline.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

namespace derg::gui {

const sim::Simulation& GuiApp::shown() const { return timeline_->view(simulation()); }

void GuiApp::timeline_reset() {
  scenario::HistoryConfig cfg;
  cfg.seconds = settings_.history_seconds;
  try {
    timeline_->reset(*session_, cfg, scenario_.outputs.log_rate);
  } catch (const std::invalid_argument& e) {
    notify(std::string("timeline: ") + e.what(), 6.0);
  }
}

void GuiApp::shown_changed() {
  // The phase-plane trail of the selected drone up to the instant shown (100 entries).
  phase_trail_.clear();
  const scenario::History* h = timeline_->history();
  const int a = selection_.empty() ? -1 : selection_.front();
  phase_trail_agent_ = a;
  if (!h || h->empty() || a < 0) return;
  const std::size_t k = timeline_->shown();
  for (std::size_t j = k >= 99 ? k - 99 : 0; j <= k; ++j) {
    const sim::StepRecord& r = h->record(j);
    if (a >= static_cast<int>(r.agents.size())) continue;
    const auto& g = r.agents[static_cast<std::size_t>(a)].gov;
    phase_trail_.push_back({static_cast<float>(g.phase_e), static_cast<float>(g.phase_edot)});
  }
}

void GuiApp::scrub_to(double t) {
  if (dsm_compare_ || !timeline_->history()) return;
  paused_ = true;
  step_requests_ = 0;
  if (!timeline_->scrubbing()) timeline_->open(*session_);
  timeline_->show(timeline_->history()->index_at(t), builder_.trails);
  shown_changed();
}

void GuiApp::scrub_step(int entries) {
  if (dsm_compare_ || !timeline_->history()) return;
  paused_ = true;
  step_requests_ = 0;
  if (!timeline_->scrubbing()) timeline_->open(*session_);
  timeline_->step(entries, builder_.trails);
  shown_changed();
}

bool GuiApp::resume_from_shown() {
  if (!timeline_->scrubbing()) return true;
  const scenario::History* h = timeline_->history();
  const bool at_present = timeline_->shown() + 1 == h->size();
  const double t = h->time(timeline_->shown());
  std::string e;
  if (!timeline_->resume(*session_, e)) {
    notify("cannot resume: " + e, 6.0);
    return false;
  }
  if (!e.empty()) notify(e, 6.0);  // restored, but the recorder file could not be cut
  // The plots forget the samples after the instant resumed from.
  while (!hist_.empty() && hist_.back().t > t + 1e-9) {
    hist_.pop_back();
    for (auto& d : hist_dsm_)
      if (!d.empty()) d.pop_back();
  }
  next_sample_t_ = hist_.empty() ? 0.0 : hist_.back().t + history_dt_;
  accum_ = 0.0;
  if (!at_present) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "resumed from t = %.2f s: the inputs given after it are discarded", t);
    notify(buf, 4.0);
  }
  return true;
}

bool GuiApp::timeline_keys(const teleop::InputEvents& ev) {
  using namespace teleop;
  if (dsm_compare_ || !timeline_->history()) return false;
  auto pressed_or_repeated = [&](int key) {
    if (ev.pressed(key)) return true;
    for (const auto& p : ev.presses)
      if (p.key == key && p.repeat) return true;
    return false;
  };
  // Left: one entry back (opens the timeline at the present); Home: the oldest entry.
  if (pressed_or_repeated(kKeyLeft)) scrub_step(-1);
  if (ev.pressed(kKeyHome)) scrub_to(-1.0);
  if (!timeline_->scrubbing()) return false;
  bool took = false;
  // Right: one entry forward; past the newest the live simulation is shown again (paused), and
  // Right steps it as before.
  if (pressed_or_repeated(kKeyRight)) {
    took = true;
    if (timeline_->shown() + 1 < timeline_->history()->size()) scrub_step(+1);
    else resume_from_shown();
  }
  // End: the present; Space: resume from the instant shown and run.
  if (ev.pressed(kKeyEnd)) scrub_to(1e300);
  if (ev.pressed(kKeySpace)) {
    took = true;
    if (resume_from_shown()) paused_ = false;
  }
  return took;
}

void GuiApp::draw_timeline(int w, int h) {
  const scenario::History* hist = timeline_->history();
  if (dsm_compare_ || !hist || hist->empty()) return;
  const bool scrub = timeline_->scrubbing();
  if (!scrub && !paused_) return;                    // shown while paused or scrubbing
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
  const std::size_t k = timeline_->shown();
  if (ImGui::Button("|<")) scrub_to(-1.0);
  ImGui::SameLine();
  if (ImGui::Button("<")) scrub_step(-1);
  ImGui::SameLine();
  if (ImGui::Button(">")) {
    if (scrub && k + 1 < n) scrub_step(+1);
    else if (scrub) resume_from_shown();
    else {
      ++step_requests_;  // live and paused: one step
    }
  }
  ImGui::SameLine();
  if (ImGui::Button(">|")) scrub_to(1e300);
  ImGui::SameLine();
  // The slider: one position per entry, the time shown as its label.
  int pos = static_cast<int>(scrub ? k : n - 1);
  char label[64];
  std::snprintf(label, sizeof label, "t = %.2f s", scrub ? hist->time(k) : simulation().time());
  ImGui::SetNextItemWidth(std::max(100.0f, ImGui::GetContentRegionAvail().x -
                                               ImGui::CalcTextSize("Resume from here").x -
                                               3.0f * ImGui::GetStyle().ItemSpacing.x));
  if (ImGui::SliderInt("##time", &pos, 0, static_cast<int>(n) - 1, label))
    scrub_to(hist->time(static_cast<std::size_t>(pos)));
  ImGui::SameLine();
  ImGui::BeginDisabled(!scrub);
  if (ImGui::Button("Resume from here") && resume_from_shown()) paused_ = false;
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

}  // namespace derg::gui
