// GuiApp's timeline operations (docs/history.md): showing a kept instant, stepping one entry
// forward or back, resuming from the instant shown, and the keys. While a past instant is shown
// the simulation is paused and every layer and panel draws the view simulation restored to it
// (GuiApp::shown()); an operator command resumes from it first. The panel is panel_timeline.cpp.
#include "core/scenario/history.h"
#include "ui/gui/gui_app.h"
#include "ui/gui/timeline.h"

#include <algorithm>
#include <cstdio>

namespace derg::gui {

const sim::Simulation& GuiApp::shown() const { return timeline_->view(simulation()); }

void GuiApp::timeline_reset() {
  scenario::HistoryConfig cfg;
  cfg.seconds = ui_.settings.history_seconds;
  if (const Error e = timeline_->reset(*session_, cfg, scenario_.outputs.log_rate))
    notify("timeline: " + e.message, 6.0);
}

void GuiApp::shown_changed() {
  // The phase-plane trail of the selected drone up to the instant shown (100 entries).
  ui_.plots.phase_trail.clear();
  const scenario::History* h = timeline_->history();
  const int a = ui_.selection.empty() ? -1 : ui_.selection.front();
  ui_.plots.phase_trail_agent = a;
  if (!h || h->empty() || a < 0) return;
  const std::size_t k = timeline_->shown();
  for (std::size_t j = k >= 99 ? k - 99 : 0; j <= k; ++j) {
    const sim::StepRecord& r = h->record(j);
    if (a >= static_cast<int>(r.agents.size())) continue;
    const governor::PhasePlane g =
        governor::phase_plane(simulation().governor_model(), r.agents[static_cast<std::size_t>(a)].gov);
    ui_.plots.phase_trail.push_back({static_cast<float>(g.e), static_cast<float>(g.edot)});
  }
}

void GuiApp::scrub_to(double t) {
  if (dsm_compare_ || !timeline_->history()) return;
  paused_ = true;
  fs_.step_requests = 0;
  if (!timeline_->scrubbing()) timeline_->open(*session_);
  timeline_->show(timeline_->history()->index_at(t), builder_.trails);
  shown_changed();
}

void GuiApp::scrub_step(int entries) {
  if (dsm_compare_ || !timeline_->history()) return;
  paused_ = true;
  fs_.step_requests = 0;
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
  if (const Error err = timeline_->resume(*session_, e)) {
    notify("cannot resume: " + err.message, 6.0);
    return false;
  }
  if (!e.empty()) notify(e, 6.0);  // restored, but the recorder file could not be cut
  // The plots forget the samples after the instant resumed from.
  while (!ui_.plots.samples.empty() && ui_.plots.samples.back().t > t + 1e-9) {
    ui_.plots.samples.pop_back();
    for (auto& d : ui_.plots.dsm)
      if (!d.empty()) d.pop_back();
  }
  ui_.plots.next_t = ui_.plots.samples.empty() ? 0.0 : ui_.plots.samples.back().t + ui_.plots.dt;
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

}  // namespace derg::gui
