// One plain-data record per control step: what the UI, the logger, replay and tests consume.
// SI units; world frame.
#pragma once

#include "core/common/types.h"
#include "core/governor/governor_config.h"

#include <cstdint>
#include <vector>

namespace derg::sim {

struct AgentRecord {
  Vec3 p = Vec3::Zero();      // position, m
  Vec3 vel = Vec3::Zero();    // velocity, m/s
  Quat q = Quat::Identity();  // attitude body→world, (w, x, y, z)
  Vec3 w = Vec3::Zero();      // body rates, rad/s
  Vec3 v = Vec3::
      Zero();  // applied reference (what the controller tracked: the governor's v, or the touch-down reference in the last part of a landing), m
  Vec3 r = Vec3::Zero();          // operator target, m
  Motors f = Motors::Zero();      // motor thrusts, N (actual, after saturation and lag)
  Motors f_cmd = Motors::Zero();  // motor thrust commands, N (after saturation)
  double thrust_cmd = 0.0;        // total thrust asked by the controller before saturation, N
  bool saturated = false;         // some motor command was clamped this step
  // Inner-loop diagnostics (docs/robustness.md §5), flying agents only (false when landed or motors off):
  double torque_share = 0.0;             // largest per-motor thrust the demanded torques needed, N
  double axis_angle = 0.0;               // angle between body z and the demanded force, rad
  bool torque_reserve_exceeded = false;  // torque_share > governor.motor_torque_reserve (the thrust bound's reserve)
  bool thrust_axis_exceeded =
      false;  // axis_angle beyond sim::kThrustAxisAllowance, or the thrust along the demanded force below T_min
  double inner_flag_t = -1e9;  // end time of the latest step with either flag, s (-1e9: none yet); kept between steps
  bool landed = false;         // resting on the floor
  bool motors_off = false;     // flight mode Disarmed (landed or emergency-stopped): no governor, no motor command
  double nearest = 1e9;        // smallest centre distance to another agent this step, m (1e9: none within 0.5 m)
  int nearest_id = -1;         // that agent (-1: none within range of the search)
  double wall_clearance =
      0;  // smallest clearance of the body sphere to walls/obstacles over the step, m; the floor is left out while landed, taking off (until the climb after clearing it ends), landing's last part or motors off
  bool violation = false;  // collided or left the room during this step
  bool stalled =
      false;  // governed, flying, reference farther than StallConfig::away from the target and not approaching it for longer than StallConfig::time
  double stalled_for = 0.0;   // time since the reference last approached its target (while away from it), s
  double gov_seconds = 0.0;   // wall time of this agent's governor update, s (not deterministic)
  governor::Diagnostics gov;  // governor diagnostics (zero in direct mode)
};

struct Violation {
  double t = 0.0;         // time of the physics substep, s
  int a = -1, b = -1;     // agents (b = -1: agent a outside the room or inside an obstacle)
  double distance = 0.0;  // centre distance (pair) or clearance (room), m
};

// A non-cooperative mover at the end of a step (docs/theory.md §15): a person or a hand-flown
// drone.
struct MoverRecord {
  Vec3 p = Vec3::Zero();    // person: foot point on the floor; drone: its centre, m
  Vec3 vel = Vec3::Zero();  // velocity over the step, m/s
  double radius = 0.0;      // body radius, m
  double height = 0.0;      // person: top above the floor, m (drone: 0)
  double reach = 0.0;       // growth the governors add (speed bound × mover_horizon), m
  double max_speed = 0.0;   // stated speed bound, m/s
  int agent = -1;           // a hand-flown drone's agent index (-1: a person)
  bool exceeded = false;    // faster than its stated bound during this step
};

struct StepRecord {
  double t = 0.0;          // time at the end of the step, s
  std::uint64_t step = 0;  // index of the step
  std::vector<AgentRecord> agents;
  std::vector<Violation> violations;  // detected during this step's physics substeps
  double min_separation = 1e9;        // smallest centre distance of any pair this step, m
  double min_clearance =
      1e9;  // smallest body clearance to room/obstacles this step (floor left out while it does not count, see wall_clearance), m
  std::vector<MoverRecord> movers;  // people first (scenario order), then hand-flown drones (agent order)
  int movers_exceeding = 0;         // movers faster than their stated bound during this step
  // Governed agents whose reference a mover's reachable set has reached at the step's end: the
  // agent could not retreat (cornered, docs/theory.md §15 case 2); contact is possible within T.
  int movers_cornered = 0;
  double min_mover_clearance = 1e9;  // smallest body–body clearance of a governed agent to a mover at the step's end, m
};

}  // namespace derg::sim
