#include "core/scenario/swap_workload.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace derg::scenario {

SwapWorkload make_swap(const SwapSpec& spec) {
  SwapWorkload w;
  sim::SimConfig& c = w.sim;
  c.agent_radius = spec.agent_radius;
  c.governor.dsm = spec.dsm;
  c.governor.protocol = spec.protocol;
  c.governor.kappa = spec.kappa;
  const int n = std::max(1, spec.agents);
  std::vector<Vec3> start;
  Vec3 half;  // half extent of the swarm's bounding box, m
  if (spec.layout == SwapLayout::Sphere) {
    const double rs = std::max(1.0, std::sqrt(n * spec.spacing * spec.spacing / (4.0 * M_PI)));
    w.sphere_radius = rs;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / n;
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double a = i * golden;
      start.emplace_back(rs * r * std::cos(a), rs * r * std::sin(a), rs * z);
    }
    half = Vec3::Constant(rs);
  } else {
    int k = 1;
    while (k * k * k < n) ++k;
    const double off = 0.5 * spec.spacing * (k - 1);
    for (int i = 0; i < k * k * k; ++i)
      start.emplace_back(spec.spacing * (i % k) - off, spec.spacing * ((i / k) % k) - off,
                         spec.spacing * (i / (k * k)) - off);
    half = Vec3::Constant(off);
  }
  // Centre the swarm in the room, `clearance` from every side; the floor is at z = 0.
  const Vec3 centre(0.0, 0.0, half.z() + spec.clearance);
  c.world.room.min = Vec3(-half.x() - spec.clearance, -half.y() - spec.clearance, 0.0);
  c.world.room.max = Vec3(half.x() + spec.clearance, half.y() + spec.clearance, 2.0 * (half.z() + spec.clearance));
  for (std::size_t i = 0; i < start.size(); ++i) {
    sim::AgentSetup a;
    a.p0 = centre + start[i];
    char name[24];
    std::snprintf(name, sizeof name, "a%zu", i);
    a.name = name;
    c.agents.push_back(a);
    w.goals.push_back(centre - start[i]);
  }
  return w;
}

std::string swap_scenario_yaml(const SwapSpec& spec, const SwapWorkload& w, double duration) {
  std::ostringstream os;
  os.precision(17);
  auto vec = [&](const Vec3& p) {
    char b[128];
    std::snprintf(b, sizeof b, "[%.17g, %.17g, %.17g]", p.x(), p.y(), p.z());
    return std::string(b);
  };
  const sim::SimConfig& c = w.sim;
  os << "# Antipodal swap (" << kSwapLayoutNames[static_cast<int>(spec.layout)] << " layout, " << c.agents.size()
     << " agents), written by derg bench --workload swap.\n";
  os << "version: 1\n";
  os << "name: swap_" << kSwapLayoutNames[static_cast<int>(spec.layout)] << "_" << c.agents.size() << "\n";
  os << "duration: " << duration << "\n";
  os << "agent_radius: " << c.agent_radius << "\n";
  os << "room: {min: " << vec(c.world.room.min) << ", max: " << vec(c.world.room.max) << "}\n";
  os << "governor: {dsm: " << governor::kDsmTypeNames[static_cast<int>(c.governor.dsm)]
     << ", protocol: " << governor::kProtocolNames[static_cast<int>(c.governor.protocol)]
     << ", kappa: " << c.governor.kappa << "}\n";
  os << "agents:\n";
  for (const sim::AgentSetup& a : c.agents) os << "  - {name: " << a.name << ", position: " << vec(a.p0) << "}\n";
  os << "targets:\n";
  for (std::size_t i = 0; i < c.agents.size(); ++i)
    os << "  - {agent: " << c.agents[i].name << ", waypoints: [{t: 0, p: " << vec(w.goals[i]) << "}]}\n";
  return os.str();
}

}  // namespace derg::scenario
