// The pair checks of sim::Simulation (detect_violations(), refresh_pairs() in
// core/sim/simulation.cpp) over the agents' reported substep positions, and the metrics of
// scenario::Session (metrics_of_step(), summary() in core/scenario/session.cpp). The lock-step
// tests compare a distributed run's log.csv and summary.json with `derg run`'s (docs/dds.md).
#include "core/dds/swarm_record.h"

#include <algorithm>
#include <cmath>

namespace derg::dds {

namespace {
// sim::Simulation's search radius of the nearest-agent metric, m (core/sim/simulation.cpp).
constexpr double kNearestRadius = 0.5;
}  // namespace

SwarmRecord::SwarmRecord(const scenario::Scenario& sc) {
  const sim::SimConfig& c = sc.sim;
  n_ = static_cast<int>(c.agents.size());
  dt_ = 1.0 / c.control_rate;
  rate_ = c.control_rate;
  substeps_ = static_cast<int>(std::lround(c.physics_rate / c.control_rate));
  dt_physics_ = dt_ / substeps_;
  R_ = c.agent_radius;
  for (const sim::AgentSetup& a : c.agents)
    a_max_ = std::max(a_max_, 4.0 * a.params.f_max / a.params.mass + a.params.gravity);
  pos_.resize(static_cast<std::size_t>(n_));
  vel_.assign(static_cast<std::size_t>(n_), Vec3::Zero());
  for (int i = 0; i < n_; ++i) {
    const sim::AgentSetup& a = c.agents[static_cast<std::size_t>(i)];
    pos_[static_cast<std::size_t>(i)] = a.p0;
    if (a.landed) pos_[static_cast<std::size_t>(i)].z() = c.world.room.min.z();
  }
  record_.agents.resize(static_cast<std::size_t>(n_));
  refresh_pairs(0.0, false);
  std::vector<std::string> names;
  for (const sim::AgentSetup& a : c.agents) names.push_back(a.name);
  metrics_.start(names, sc.outputs.settle_tolerance, rate_, pos_);  // the targets start at the initial positions
}

void SwarmRecord::refresh_pairs(double t, bool record_violations) {
  double v_max = 0.0;
  for (const Vec3& v : vel_) v_max = std::max(v_max, v.norm());
  const double reach = 2.0 * R_ + 2.0 * (v_max * dt_ + 0.5 * a_max_ * dt_ * dt_) + 1e-9;
  const double radius = std::max(kNearestRadius, reach);
  const double r2 = radius * radius, reach2 = reach * reach;
  std::vector<char> close(static_cast<std::size_t>(n_), 0);
  for (int i = 0; i < n_; ++i) {
    sim::AgentRecord& rec = record_.agents[static_cast<std::size_t>(i)];
    for (int j = 0; j < n_; ++j) {
      if (j == i || (pos_[j] - pos_[i]).squaredNorm() > r2) continue;
      const double d = (pos_[j] - pos_[i]).norm();
      if (d < rec.nearest || (d == rec.nearest && j < rec.nearest_id)) {
        rec.nearest = d;
        rec.nearest_id = j;
      }
      if (j > i && d < reach) close[static_cast<std::size_t>(i)] = 1;
    }
  }
  candidates_.clear();
  for (int i = 0; i < n_; ++i) {
    if (!close[static_cast<std::size_t>(i)]) continue;
    for (int j = i + 1; j < n_; ++j) {
      if ((pos_[j] - pos_[i]).squaredNorm() > reach2) continue;
      candidates_.emplace_back(i, j);
      const double d = (pos_[j] - pos_[i]).norm();
      if (record_violations && d < 2.0 * R_) {
        record_.agents[i].violation = record_.agents[j].violation = true;
        record_.violations.push_back(sim::Violation{t, i, j, d});
      }
    }
  }
}

const sim::StepRecord& SwarmRecord::step(std::uint64_t k, std::vector<AgentPart>& parts, double step_seconds) {
  const double t0 = static_cast<double>(k) * dt_;
  record_.violations.clear();
  for (int i = 0; i < n_; ++i) {
    sim::AgentRecord& rec = record_.agents[static_cast<std::size_t>(i)];
    rec = parts[static_cast<std::size_t>(i)].rec;
    rec.nearest = 1e9;
    rec.nearest_id = -1;
  }
  for (int s = 0; s < substeps_; ++s) {
    const double t = t0 + (s + 1) * dt_physics_;
    // The agents' wall violations (their time within the step is not reported: the substep's).
    if (s + 1 == substeps_)
      for (int i = 0; i < n_; ++i)
        for (int w = 0; w < parts[static_cast<std::size_t>(i)].wall_violations; ++w)
          record_.violations.push_back(sim::Violation{t, i, -1, record_.agents[i].wall_clearance});
    for (int i = 0; i < n_; ++i) pos_[static_cast<std::size_t>(i)] = parts[static_cast<std::size_t>(i)].sub[s];
    if (s + 1 < substeps_) {
      for (const auto& [i, j] : candidates_) {
        const double d = (pos_[j] - pos_[i]).norm();
        if (d < 2.0 * R_) {
          record_.agents[i].violation = record_.agents[j].violation = true;
          record_.violations.push_back(sim::Violation{t, i, j, d});
        }
        for (const auto& [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
          sim::AgentRecord& rec = record_.agents[a];
          if (d < rec.nearest) {
            rec.nearest = d;
            rec.nearest_id = b;
          }
        }
      }
      continue;
    }
    for (int i = 0; i < n_; ++i) vel_[static_cast<std::size_t>(i)] = record_.agents[i].vel;
    refresh_pairs(t, true);
  }
  record_.t = t0 + dt_;
  record_.step = k;
  double min_sep = 1e9, min_clear = 1e9;
  for (const sim::AgentRecord& rec : record_.agents) {
    min_sep = std::min(min_sep, rec.nearest);
    min_clear = std::min(min_clear, rec.wall_clearance);
  }
  record_.min_separation = min_sep;
  record_.min_clearance = min_clear;
  steps_done_ = k + 1;

  metrics_.observe(record_, t0, step_seconds);
  return record_;
}

scenario::RunSummary SwarmRecord::summary() const { return metrics_.summary(static_cast<double>(steps_done_) * dt_); }

}  // namespace derg::dds
