#include "core/sim/simulation.h"

#include "core/governor/error_margin.h"

#include <cmath>
#include <sstream>

namespace derg::sim {

Error SimConfig::validate() const {
  std::ostringstream os;
  auto fail = [&](const std::string& s) {
    if (os.tellp() > 0) os << "; ";
    os << s;
  };
  auto range = [&](const char* name, double x, double lo, double hi, bool lo_open) {
    if (!(std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi)) {
      std::ostringstream m;
      m << name << " = " << x << " is outside " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
      fail(m.str());
    }
  };
  if (const Error e = world.room.validate()) fail(e.message);
  for (std::size_t k = 0; k < world.cylinders.size(); ++k) {
    const auto& c = world.cylinders[k];
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !(c.radius > 0.0) || !std::isfinite(c.radius))
      fail("obstacle " + std::to_string(k) + " has a non-finite position or a radius that is not > 0");
  }
  range("agent_radius", agent_radius, 0.0, 1.0, true);
  range("physics_rate", physics_rate, 1000.0, 100000.0, false);
  range("control_rate", control_rate, 10.0, 10000.0, false);
  if (std::isfinite(physics_rate) && std::isfinite(control_rate) && control_rate > 0) {
    const double ratio = physics_rate / control_rate;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0)
      fail("physics_rate must be a whole multiple of control_rate (got " + std::to_string(physics_rate) + " / " +
           std::to_string(control_rate) + ")");
  }
  range("noise.position_std", noise.position_std, 0.0, 0.1, false);
  range("noise.velocity_std", noise.velocity_std, 0.0, 1.0, false);
  range("noise.position_bound", noise.position_bound, 0.0, 0.1, false);
  range("noise.velocity_bound", noise.velocity_bound, 0.0, 1.0, false);
  range("noise.bias_period", noise.bias_period, 0.0, 3600.0, true);
  range("channel.range", channel.range, 0.0, 1e9, true);
  range("channel.delay", channel.delay, 0.0, 1.0, false);
  range("channel.loss", channel.loss, 0.0, 0.999, false);
  range("channel.timeout", channel.timeout, 0.0, 10.0, true);
  range("stall.time", stall.time, 0.0, 3600.0, true);
  range("stall.progress", stall.progress, 0.0, 1.0, true);
  range("stall.away", stall.away, 0.0, 10.0, true);
  if (const Error e = gains.validate()) fail("controller: " + e.message);
  range("mover_horizon", mover_horizon, 0.0, 10.0, false);
  if (movers.size() > 1000) fail("at most 1000 movers are supported");
  for (std::size_t k = 0; k < movers.size(); ++k)
    if (const Error e = validate_mover(movers[k], static_cast<int>(k), world.room.max.z() - world.room.min.z()))
      fail(e.message);
  for (std::size_t i = 0; i < agents.size(); ++i)
    if (const Error e = validate_hand_flown(agents[i].hand_flown, static_cast<int>(i))) fail(e.message);
  if (agents.empty()) fail("there must be at least one agent");
  if (agents.size() > 100000) fail("at most 100000 agents are supported");
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const AgentSetup& a = agents[i];
    const std::string who = "agent " + std::to_string(i) + (a.name.empty() ? "" : " (" + a.name + ")");
    if (const Error e = a.params.validate()) {
      fail(who + ": " + e.message);
      continue;
    }
    // One governor model serves every agent (docs/theory.md §16): one vehicle type.
    if (a.params.type != agents.front().params.type) {
      fail(who + ": vehicle type " + model::kVehicleTypeNames[static_cast<int>(a.params.type)] + " differs from " +
           model::kVehicleTypeNames[static_cast<int>(agents.front().params.type)] +
           ", the first agent's: every agent flies the same vehicle type");
      continue;
    }
    // The governor model (and make_model's model-gap check) is built for the first agent's
    // vehicle; every other agent's motor lag must lie in the same measured envelope
    // (docs/robustness.md §5).
    const double u = governor.kappa * governor.rho_max;
    if (i > 0 && governor.model_margin_auto && !governor::model_gap_cover(u, a.params.motor_tau, governor.protocol) &&
        governor::model_gap_cover(u, agents.front().params.motor_tau, governor.protocol)) {
      std::ostringstream m;
      m << who << ": motor_tau = " << a.params.motor_tau
        << " s is outside the measured model-gap envelope of governor.model_margin_auto (docs/robustness.md §5)";
      fail(m.str());
    }
    if (!a.p0.allFinite() || !std::isfinite(a.yaw0)) {
      fail(who + ": initial position or yaw is not finite");
      continue;
    }
    // Landed agents sit on the floor; the floor itself does not count against them.
    Vec3 p = a.p0;
    if (a.landed) p.z() = world.room.min.z() + agent_radius;
    if (world.clearance(p, agent_radius) < 0.0)
      fail(who + ": starts inside a wall or an obstacle (its body of radius " + std::to_string(agent_radius) +
           " m must fit in the room)");
  }
  // Overlaps, found with the neighbour grid (O(N)); landed agents count at floor height.
  if (os.tellp() == 0) {
    std::vector<Vec3> p0(agents.size());
    for (std::size_t i = 0; i < agents.size(); ++i) {
      p0[i] = agents[i].p0;
      if (agents[i].landed) p0[i].z() = world.room.min.z();
    }
    world::NeighbourGrid grid;
    grid.build(p0, 2.0 * agent_radius);
    std::vector<int> nb;
    int reported = 0;
    for (std::size_t i = 0; i < agents.size() && reported < 5; ++i) {
      grid.query(static_cast<int>(i), 2.0 * agent_radius, nb);
      for (int j : nb) {
        const double d = (p0[i] - p0[j]).norm();
        if (j <= static_cast<int>(i) || d >= 2.0 * agent_radius) continue;
        fail("agents " + std::to_string(i) + " and " + std::to_string(j) + " start overlapping (" + std::to_string(d) +
             " m apart, need ≥ 2 agent_radius = " + std::to_string(2.0 * agent_radius) + " m)");
        ++reported;
      }
    }
  }
  return Error{os.str()};
}

Error SimConfig::validate_start() const {
  std::ostringstream os;
  auto fail = [&](const std::string& m) {
    if (os.tellp() > 0) os << "; ";
    os << m;
  };
  const governor::GovernorConfig& g = governor;
  if (!(use_governor && g.protocol == governor::Protocol::Spheres && !g.sphere_adaptive)) return {};
  if (!(std::isfinite(g.sphere_radius) && std::isfinite(g.delta_a) && std::isfinite(g.kappa * g.rho_max) &&
        control_rate > 0.0))
    return {};
  // Fixed spheres (docs/theory.md §6.4): a pair whose references start inside each other's δ_a
  // layer can only move apart, and a ring or lattice of such pairs cannot move at all.
  std::vector<Vec3> p0(agents.size());
  for (std::size_t i = 0; i < agents.size(); ++i) {
    p0[i] = agents[i].p0;
    if (agents[i].landed) p0[i].z() = world.room.min.z();
  }
  const Vec3 w = g.agent_xy_only ? Vec3(1.0, 1.0, 0.0) : Vec3(1.0, 1.0, 1.0 / g.agent_z_scale);
  const double need = 2.0 * agent_radius + 2.0 * g.sphere_radius + g.delta_a + g.kappa * g.rho_max / control_rate;
  world::NeighbourGrid grid;
  grid.build(p0, need);
  std::vector<int> nb;
  int reported = 0;
  for (std::size_t i = 0; i < agents.size() && reported < 5; ++i) {
    grid.query(static_cast<int>(i), need, nb);
    for (int j : nb) {
      const double d = w.cwiseProduct(p0[i] - p0[j]).norm();
      if (j <= static_cast<int>(i) || d > need || reported >= 5) continue;
      std::ostringstream m;
      m << "agents " << i << " and " << j << " start " << d
        << " m apart (agent metric), inside each other's delta_a layer of the sphere protocol with fixed "
           "spheres: they need at least "
        << need
        << " m (2 agent_radius + 2 governor.sphere_radius + governor.delta_a + one step), or "
           "governor.sphere_adaptive: true";
      fail(m.str());
      ++reported;
    }
  }
  return Error{os.str()};
}

Error SimConfig::validate_first_contact(const governor::Model& m) const {
  if (!(channel.range < 1e8)) return {};  // unlimited: every neighbour is in range
  const double Ts = 1.0 / control_rate;
  const double least = least_range(m, channel, Ts);
  if (channel.range >= least) return {};
  std::ostringstream os;
  os << "channel.range = " << channel.range << " m cannot hear a neighbour before it can act: it must be ≥ " << least
     << " m (for channel.loss = " << channel.loss << ", channel.delay = " << channel.delay
     << " s and these governor settings)";
  return Error{os.str()};
}

}  // namespace derg::sim
