// The antipodal-swap workload: the crowd benchmark of `derg bench --workload swap` and of the
// arrival tests. N agents start on a Fibonacci sphere (goal: the antipodal point) or on a cubic
// lattice (goal: the point reflection through its centre), so that every straight path crosses
// the centre at about the same time: the hardest case for liveness. SI units.
#pragma once

#include "core/common/types.h"
#include "core/governor/governor_config.h"
#include "core/sim/simulation.h"

#include <string>
#include <vector>

namespace derg::scenario {

enum class SwapLayout { Sphere, Room };
inline constexpr const char* kSwapLayoutNames[2] = {"sphere", "room"};

struct SwapSpec {
  SwapLayout layout = SwapLayout::Sphere;
  int agents = 64;  // N; the room layout rounds up to a full cube
  governor::DsmType dsm = governor::DsmType::Lyapunov;
  governor::Protocol protocol = governor::Protocol::Tubes;
  double agent_radius = 0.15;  // R, m: centres closer than 2R collide
  double kappa = 1.0;          // κ, m/s
  double spacing = 0.6;        // lattice spacing (room), and the area per agent of the sphere is spacing², m
  double clearance = 1.5;      // from the swarm's bounding box to every wall, floor and ceiling, m
};

struct SwapWorkload {
  sim::SimConfig sim;        // room, agents and governor (every other setting default)
  std::vector<Vec3> goals;   // goal of each agent, m
  double sphere_radius = 0;  // radius of the Fibonacci sphere (sphere layout), m
};

// Builds the workload. Sphere layout: radius Rs = max(1, sqrt(N·spacing²/(4π))), point i at
// z = 1 − 2(i + ½)/N, r = sqrt(1 − z²), azimuth i·π(3 − √5), scaled by Rs about the centre.
// Room layout: a k×k×k lattice (k = ⌈N^(1/3)⌉) with the given spacing. The room leaves
// `clearance` on every side.
SwapWorkload make_swap(const SwapSpec& spec);

// The workload as a scenario file (docs/scenario-format.md) that `derg run` and `derg gui` open:
// agents, their goals as targets at t = 0, room, agent radius and governor settings.
std::string swap_scenario_yaml(const SwapSpec& spec, const SwapWorkload& w, double duration);

}  // namespace derg::scenario
