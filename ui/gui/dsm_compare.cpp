#include "ui/gui/dsm_compare.h"

namespace derg::gui {

std::unique_ptr<DsmCompare> DsmCompare::create(const scenario::Scenario& sc, scenario::Session& main, Error& err) {
  err.clear();
  std::unique_ptr<DsmCompare> c(new DsmCompare(main));
  c->main_view_ = static_cast<int>(main.sim().config().governor.dsm);
  for (int k = 0; k < kViews; ++k) {
    c->dsm_[static_cast<std::size_t>(k)] = static_cast<governor::DsmType>(k);
    if (k == c->main_view_) continue;
    scenario::Scenario copy = sc;
    copy.sim = main.sim().config();
    copy.sim.governor.dsm = static_cast<governor::DsmType>(k);
    auto& s = c->copies_[static_cast<std::size_t>(k)];
    s = scenario::Session::create(copy, {}, err);
    if (!s) return nullptr;
    if (!main.script_on()) s->set_script(false);
  }
  c->reset();
  return c;
}

sim::Simulation& DsmCompare::sim(int k) {
  return k == main_view_ ? main_->sim() : copies_[static_cast<std::size_t>(k)]->sim();
}

const sim::Simulation& DsmCompare::sim(int k) const {
  return k == main_view_ ? main_->sim() : copies_[static_cast<std::size_t>(k)]->sim();
}

void DsmCompare::reset() {
  for (int k = 0; k < kViews; ++k) {
    if (k != main_view_) copies_[static_cast<std::size_t>(k)]->reset();
    builders_[static_cast<std::size_t>(k)].reset();
    track_[static_cast<std::size_t>(k)] = Track{};
    track_[static_cast<std::size_t>(k)].r = sim(k).targets();
  }
}

void DsmCompare::command(const scenario::TargetCommand& c) {
  if (c.kind == scenario::CommandKind::Governor && c.setting == scenario::governor_setting_index("dsm")) return;
  // A copy's refusal is not reported: the main session's result is what the operator sees.
  for (int k = 0; k < kViews; ++k)
    if (k != main_view_) (void)copies_[static_cast<std::size_t>(k)]->command(c);
}

void DsmCompare::set_script(bool on) {
  for (int k = 0; k < kViews; ++k)
    if (k != main_view_) copies_[static_cast<std::size_t>(k)]->set_script(on);
}

void DsmCompare::step_copies() {
  for (int k = 0; k < kViews; ++k)
    if (k != main_view_) copies_[static_cast<std::size_t>(k)]->step();
}

void DsmCompare::observe() {
  for (int k = 0; k < kViews; ++k) {
    const sim::Simulation& s = sim(k);
    Track& tr = track_[static_cast<std::size_t>(k)];
    if (s.targets() != tr.r) {
      // The change took effect at the start of the step just taken.
      tr.r = s.targets();
      tr.t_change = s.time() - 1.0 / s.config().control_rate;
      tr.arrival.reset();
      tr.changed = true;
    }
    if (k != main_view_) builders_[static_cast<std::size_t>(k)].observe(s.record());
    if (!tr.changed || tr.arrival) continue;
    bool all = true;
    for (int i = 0; i < s.num_agents() && all; ++i)
      all = (s.states()[static_cast<std::size_t>(i)].p - tr.r[static_cast<std::size_t>(i)]).norm() <= tolerance;
    if (all) tr.arrival = s.time() - tr.t_change;
  }
}

double DsmCompare::since_change(int k) const {
  const Track& tr = track_[static_cast<std::size_t>(k)];
  return tr.changed ? sim(k).time() - tr.t_change : 0.0;
}

}  // namespace derg::gui
