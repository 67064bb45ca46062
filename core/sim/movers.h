// Non-cooperative movers (docs/theory.md §15): people walking through the room and drones flown
// by hand. Neither sends a message; the governed agents know each one by its measured body and a
// stated speed bound, and keep out of the set it can reach within the reaction time.
#pragma once

#include "core/common/error.h"
#include "core/common/types.h"

#include <string>
#include <vector>

namespace derg::sim {

// A point of a person's path: at time t the person stands at (x, y).
struct MoverWaypoint {
  double t = 0.0;  // s, strictly increasing along a path
  double x = 0.0;  // m
  double y = 0.0;  // m
};

// A person: a vertical capsule standing on the floor, radius `radius`, top at `height` above the
// floor, walking its path (linear between waypoints; before the first it stands at the first,
// after the last at the last) until a goal is given (Simulation::set_mover_goal, a GUI drag):
// from then on it walks straight to the goal at max_speed.
struct MoverSetup {
  std::string name;
  double radius = 0.25;             // m; valid (0, 2]
  double height = 1.8;              // m above the floor; valid (radius, room height]
  double max_speed = 1.0;           // the speed bound the governors assume, m/s; valid (0, 10]
  std::vector<MoverWaypoint> path;  // at least one waypoint
};

// A drone taken out of the governor and flown by hand: its reference follows the operator's
// target through a speed and acceleration limit (below the stated bounds when `enforce`), it
// sends no message, and its neighbours treat it as a mover with speed bound max_speed.
// `on` is whether it starts flown by hand; the bounds also apply when it is taken by hand at run
// time (Simulation::set_hand_flown), with these defaults when the scenario gives none.
struct HandFlown {
  bool on = false;
  double max_speed = 0.5;  // stated speed bound, m/s; valid (0, 10]
  double max_accel = 2.0;  // stated acceleration bound, m/s²; valid (0, 50]
  // true: the reference is shaped to kHandShaping × the bounds; false: the reference jumps to the
  // target (a pilot who ignores the bounds; the run reports each step the drone exceeds them).
  bool enforce = true;
};

// The reference of a hand-flown drone is limited to this fraction of its stated bounds, so that
// the drone's own tracking overshoot stays within them.
inline constexpr double kHandShaping = 0.8;

// Position of a person on its path at time t (z = 0), m.
Vec3 mover_path_position(const MoverSetup& m, double t);

// No error when valid, else a message naming movers[index] and the field.
Error validate_mover(const MoverSetup& m, int index, double room_height);
Error validate_hand_flown(const HandFlown& h, int agent);

}  // namespace derg::sim
