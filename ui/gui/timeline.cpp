// The GUI's timeline (timeline.h, docs/history.md).
#include "ui/gui/timeline.h"

#include <algorithm>

namespace derg::gui {

Error Timeline::reset(const scenario::Session& s, const scenario::HistoryConfig& cfg, double log_rate) {
  const sim::SimConfig& c = s.sim().config();
  Error err;
  hist_ = scenario::History::create(cfg, c.control_rate, log_rate, err);
  if (!hist_) return err;
  view_ = std::make_unique<sim::Simulation>(c);
  shown_ = -1;
  hist_->capture(s);
  return {};
}

void Timeline::observe(const scenario::Session& s) {
  if (hist_ && !scrubbing()) hist_->observe(s);
}

void Timeline::open(const scenario::Session& s) {
  if (!hist_ || scrubbing()) return;
  hist_->capture(s);
  shown_ = static_cast<long>(hist_->size()) - 1;
  (void)view_->restore(hist_->at(static_cast<std::size_t>(shown_)).sim);  // same configuration: fits
}

void Timeline::show(std::size_t k, scene::TrailHistory& trails) {
  if (!hist_ || hist_->empty() || !scrubbing()) return;
  k = std::min(k, hist_->size() - 1);
  if (static_cast<long>(k) == shown_ && view_->step_count() == hist_->step(k)) return;
  if (const Error e = view_->restore(hist_->at(k).sim)) {
    error_ = e.message;
    return;
  }
  shown_ = static_cast<long>(k);
  // The trails as they were: the entries of the last trail span before k.
  trails.clear();
  const std::size_t span = 1200;  // entries (24 s at 50 Hz): more than any trail keeps
  for (std::size_t j = k > span ? k - span : 0; j <= k; ++j)
    if (hist_->step(j) > 0) trails.push(hist_->record(j));
}

void Timeline::step(int d, scene::TrailHistory& trails) {
  const long k = std::max(0L, static_cast<long>(shown()) + d);
  show(static_cast<std::size_t>(k), trails);
}

Error Timeline::resume(scenario::Session& s, std::string& warning) {
  warning.clear();
  if (!scrubbing()) return {};
  if (Error e = hist_->resume(static_cast<std::size_t>(shown_), s, warning)) return e;
  // The trails shown are those of the resumed instant: kept.
  shown_ = -1;
  return {};
}

}  // namespace derg::gui
