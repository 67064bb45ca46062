#include "core/scenario/crossing_workload.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace derg::scenario {

SwapWorkload make_crossing(const CrossingSpec& spec) {
  SwapWorkload w;
  sim::SimConfig& c = w.sim;
  c.agent_radius = spec.agent_radius;
  c.governor.dsm = spec.dsm;
  c.governor.protocol = spec.protocol;
  c.governor.kappa = spec.kappa;
  const int n = std::max(1, spec.agents);
  const int k_streams = std::clamp(spec.streams, 1, 16);
  const int per_stream = (n + k_streams - 1) / k_streams;
  const double length = 2.0 * spec.lead + (per_stream - 1) * spec.spacing;
  // Starts and goals lie within lead + (n_s − 1)·spacing of the crossing point.
  const double half = spec.lead + (per_stream - 1) * spec.spacing + spec.clearance;
  c.world.room.min = Vec3(-half, -half, 0.0);
  c.world.room.max = Vec3(half, half, 2.0 * spec.altitude);
  const Vec3 centre(0.0, 0.0, spec.altitude);
  for (int i = 0; i < n; ++i) {
    const int k = i % k_streams, j = i / k_streams;
    const double th = M_PI * k / k_streams;
    const Vec3 u(std::cos(th), std::sin(th), 0.0);
    sim::AgentSetup a;
    a.p0 = centre - (spec.lead + j * spec.spacing) * u;
    char name[24];
    std::snprintf(name, sizeof name, "a%d", i);
    a.name = name;
    c.agents.push_back(a);
    w.goals.push_back(a.p0 + length * u);
  }
  return w;
}

}  // namespace derg::scenario
