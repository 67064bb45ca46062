// Flight modes of the agents and the landing sequence (users.md: land, emergency stop, arm):
// which mode each agent is in, where a landing goes, and the controller's reference in the last
// part of a landing.
#pragma once

#include "core/common/types.h"
#include "core/governor/governor.h"
#include "core/model/quadrotor.h"

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace derg::sim {

// Flight mode of one agent: the operator's land / emergency stop / take-off (users.md).
enum class FlightMode : std::uint8_t {
  Flying,    // governed (or direct) flight towards the target
  Landing,   // going down to the floor under the landing point, then Disarmed
  Disarmed,  // motors off (landed, or after an emergency stop): falls, rests, ignores targets
};

// Speed at which the reference goes down the last part of a landing (below the governor's floor
// margin), m/s.
inline constexpr double kTouchdownSpeed = 0.25;

// Landing column check: true when no object a neighbour broadcast (its position, its reference and
// its sphere or tube axis of radius msg.radius) comes within 2R + radius + 5 cm, horizontally, of
// the vertical line through `ref` anywhere below the height `top` (the landing body's top). A
// tube counts along its whole axis, not only at its ends. Messages from `self` are skipped.
bool landing_column_clear(const Vec3& ref, double top, double agent_radius, int self,
                          std::span<const governor::Message* const> msgs);

// What a Disarmed agent broadcasts (docs/robustness.md §7): the set it can reach falling with
// its motors off from the measured state x (true state within ε_p = error_position, ε_v =
// error_velocity of it) until it rests on the floor at floor_z. Ballistic flight plus the thrust
// the motors still give while their lag τ_m decays (at most (Σf/m)·τ_m of extra velocity, any
// direction): a capsule on the chord from p to the landing point, its radius the parabola's
// largest distance from the chord plus (Σf/m·τ_m + ε_v)·T_fall + ε_p. A landed agent: its
// position, radius ε_p. Tubes: the capsule as the tube; spheres: a sphere around the capsule's
// middle, its radius capped at sphere_radius (which then need not cover a long fall).
void fall_message(const model::QuadState& x, const model::VehicleParams& prm, double floor_z,
                  const governor::GovernorConfig& g, governor::Message& m);
// A Landing agent in the last part of its landing (FlightModes::touching_down): its broadcast
// extended to cover the descent to the floor, a vertical capsule under the reference m.v down to
// floor_z holding the governor's object (docs/robustness.md §7). Spheres: as in fall_message.
void touchdown_message(double floor_z, const governor::GovernorConfig& g, governor::Message& m);

// Per-agent flight modes and landing state.
class FlightModes {
 public:
  // n agents, all Flying.
  void reset(std::size_t n);
  FlightMode mode(std::size_t i) const { return static_cast<FlightMode>(mode_[i]); }
  bool disarmed(std::size_t i) const { return mode_[i] == static_cast<std::uint8_t>(FlightMode::Disarmed); }
  // In the last part of a landing (the controller's reference goes down below the governor's).
  bool touching_down(std::size_t i) const { return !std::isnan(touchdown_z_[i]); }
  // The point on the floor a Landing agent goes to, m.
  const Vec3& land_point(std::size_t i) const { return land_point_[i]; }
  // Emergency stop: Disarmed.
  void stop(std::size_t i);
  // A Flying agent starts landing at the point on the floor (height floor_z) under its reference
  // v; returns false (no change) when it is not Flying.
  bool start_landing(std::size_t i, const Vec3& v, double floor_z);
  // Flying again; returns false (no change) when it was Flying already.
  bool arm(std::size_t i);
  // The controller's reference of a Landing agent this step, from the governor's reference
  // `ref`: once the governor has brought it into the floor's influence margin (R + ζ_w above the
  // floor; in direct mode at once) and the drone is near it and slow, it goes on straight down to
  // below the floor at kTouchdownSpeed, as long as no neighbour's broadcast object (`inbox`) is in
  // the column under it. `dt`: control period, s.
  Vec3 landing_reference(std::size_t i, Vec3 ref, const model::QuadState& measured, double floor_z, double agent_radius,
                         double zeta_w, bool governed, double dt, std::span<const governor::Message* const> inbox);
  // Touch-down ends a landing: a Landing agent that rests on the floor is Disarmed.
  void touch_down(std::size_t i, bool landed);

 private:
  std::vector<std::uint8_t> mode_;   // FlightMode of each agent
  std::vector<Vec3> land_point_;     // Landing: the point on the floor below the reference, m
  std::vector<double> touchdown_z_;  // Landing, last part: the controller's reference height, m (NaN: not yet)
};

}  // namespace derg::sim
