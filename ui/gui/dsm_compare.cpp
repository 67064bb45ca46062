#include "ui/gui/dsm_compare.h"

#include <stdexcept>

namespace derg::gui {

DsmCompare::DsmCompare(const scenario::Scenario& sc, sim::Simulation& main) : main_(&main), script_(sc.script) {
  main_view_ = static_cast<int>(main.config().governor.dsm);
  for (int k = 0; k < kViews; ++k) {
    dsm_[static_cast<std::size_t>(k)] = static_cast<governor::DsmType>(k);
    if (k == main_view_) continue;
    sim::SimConfig cfg = main.config();
    cfg.governor.dsm = static_cast<governor::DsmType>(k);
    copies_[static_cast<std::size_t>(k)] = std::make_unique<sim::Simulation>(cfg);
  }
  reset();
}

sim::Simulation& DsmCompare::sim(int k) {
  return k == main_view_ ? *main_ : *copies_[static_cast<std::size_t>(k)];
}

const sim::Simulation& DsmCompare::sim(int k) const {
  return k == main_view_ ? *main_ : *copies_[static_cast<std::size_t>(k)];
}

void DsmCompare::reset() {
  for (int k = 0; k < kViews; ++k) {
    if (k != main_view_) copies_[static_cast<std::size_t>(k)]->reset();
    scripts_[static_cast<std::size_t>(k)] = scenario::CommandQueue(script_);
    builders_[static_cast<std::size_t>(k)].reset();
    track_[static_cast<std::size_t>(k)] = Track{};
    track_[static_cast<std::size_t>(k)].r = sim(k).targets();
  }
}

void DsmCompare::command(const scenario::TargetCommand& c) {
  if (c.kind == scenario::CommandKind::Governor && c.setting == scenario::governor_setting_index("dsm")) return;
  std::string err;
  for (int k = 0; k < kViews; ++k)
    if (k != main_view_) scenario::apply_command(*copies_[static_cast<std::size_t>(k)], c, err);
}

void DsmCompare::step_copies(bool play_script) {
  for (int k = 0; k < kViews; ++k) {
    if (k == main_view_) continue;
    sim::Simulation& s = *copies_[static_cast<std::size_t>(k)];
    if (play_script) scripts_[static_cast<std::size_t>(k)].apply_due(s);
    s.step();
  }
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
