// The GUI's timeline (timeline.h, docs/history.md).
#include "ui/gui/timeline.h"

#include <algorithm>

namespace derg::gui {

void Timeline::reset(const scenario::Session& s, const scenario::HistoryConfig& cfg, double log_rate) {
  const sim::SimConfig& c = s.sim().config();
  ui_.plots.samples = std::make_unique<scenario::History>(cfg, c.control_rate, log_rate);
  view_ = std::make_unique<sim::Simulation>(c);
  shown_ = -1;
  ui_.plots.samples->capture(s);
}

void Timeline::observe(const scenario::Session& s) {
  if (ui_.plots.samples && !scrubbing()) ui_.plots.samples->observe(s);
}

void Timeline::open(const scenario::Session& s) {
  if (!ui_.plots.samples || scrubbing()) return;
  ui_.plots.samples->capture(s);
  shown_ = static_cast<long>(ui_.plots.samples->size()) - 1;
  std::string e;
  view_->restore(ui_.plots.samples->at(static_cast<std::size_t>(shown_)).sim, e);
}

void Timeline::show(std::size_t k, scene::TrailHistory& trails) {
  if (!ui_.plots.samples || ui_.plots.samples->empty() || !scrubbing()) return;
  k = std::min(k, ui_.plots.samples->size() - 1);
  if (static_cast<long>(k) == shown_ && view_->step_count() == ui_.plots.samples->step(k)) return;
  if (!view_->restore(ui_.plots.samples->at(k).sim, error_)) return;
  shown_ = static_cast<long>(k);
  // The trails as they were: the entries of the last trail span before k.
  trails.clear();
  const std::size_t span = 1200;  // entries (24 s at 50 Hz): more than any trail keeps
  for (std::size_t j = k > span ? k - span : 0; j <= k; ++j)
    if (ui_.plots.samples->step(j) > 0) trails.push(ui_.plots.samples->record(j));
}

void Timeline::step(int d, scene::TrailHistory& trails) {
  const long k = std::max(0L, static_cast<long>(shown()) + d);
  show(static_cast<std::size_t>(k), trails);
}

bool Timeline::resume(scenario::Session& s, std::string& error) {
  if (!scrubbing()) return true;
  if (!ui_.plots.samples->resume(static_cast<std::size_t>(shown_), s, error)) return false;
  // The trails shown are those of the resumed instant: kept.
  shown_ = -1;
  return true;
}

}  // namespace derg::gui
