// Helpers for the governor's closed-loop tests: scenario set-up and metrics over sim::Simulation.
#pragma once

#include "core/common/rng.h"
#include "core/governor/governor.h"
#include "core/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace derg::govtest {

inline sim::SimConfig base_config(governor::DsmType dsm, governor::Protocol proto, const std::vector<Vec3>& starts) {
  sim::SimConfig c;
  c.governor.dsm = dsm;
  c.governor.protocol = proto;
  c.physics_rate = 1000.0;
  c.control_rate = 500.0;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    sim::AgentSetup a;
    a.p0 = starts[i];
    a.name = "cf" + std::to_string(i + 1);
    c.agents.push_back(a);
  }
  c.governor.neighbour_timeout = c.channel.timeout;
  return c;
}

// A minimum separation as text: the record measures centre distances below 0.5 m only and
// holds 1e9 when no pair came that close.
inline std::string sep_text(double min_sep) {
  if (min_sep >= 1e8) return "above 0.5 m";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f m", min_sep);
  return b;
}

// Running metrics over every control step (violations are counted by the simulation per
// physics substep).
struct Metrics {
  double min_sep = 1e9;                   // smallest pair centre distance, m
  double min_clear = 1e9;                 // smallest body clearance to room/obstacles, m
  double max_thrust = 0.0;                // largest requested total thrust, N
  double min_thrust = 1e9;                // smallest requested total thrust (airborne), N
  double max_fcmd = 0.0, min_fcmd = 1e9;  // motor command range, N
  int saturated_steps = 0;                // steps with any motor clamped
  std::uint64_t violations = 0;
  void take(const sim::Simulation& s) {
    const sim::StepRecord& rec = s.record();
    min_sep = std::min(min_sep, rec.min_separation);
    min_clear = std::min(min_clear, rec.min_clearance);
    for (const sim::AgentRecord& a : rec.agents) {
      if (a.landed) continue;
      max_thrust = std::max(max_thrust, a.thrust_cmd);
      min_thrust = std::min(min_thrust, a.thrust_cmd);
      max_fcmd = std::max(max_fcmd, a.f_cmd.maxCoeff());
      min_fcmd = std::min(min_fcmd, a.f_cmd.minCoeff());
      saturated_steps += a.saturated;
    }
    violations = s.violation_count();
  }
};

// Runs until t_end, collecting metrics every step.
inline void run(sim::Simulation& s, double t_end, Metrics& m) {
  while (s.time() < t_end - 1e-12) {
    s.step();
    m.take(s);
  }
}

// True if every agent is within tol of its target (targets clamped like the governor does is
// the caller's job).
inline bool all_within(const sim::Simulation& s, const std::vector<Vec3>& goal, double tol) {
  for (int i = 0; i < s.num_agents(); ++i)
    if ((s.states()[i].p - goal[i]).norm() > tol) return false;
  return true;
}

// Runs until every agent is within tol of goal and stays there for hold seconds, or t_max.
// Returns the arrival time (first entry of the final settled interval), or -1.
inline double run_until_arrived(sim::Simulation& s, const std::vector<Vec3>& goal, double tol, double t_max, Metrics& m,
                                double hold = 0.3) {
  double since = -1.0;
  while (s.time() < t_max - 1e-12) {
    s.step();
    m.take(s);
    if (all_within(s, goal, tol)) {
      if (since < 0.0) since = s.time();
      if (s.time() - since >= hold) return since;
    } else {
      since = -1.0;
    }
  }
  return -1.0;
}

}  // namespace derg::govtest
