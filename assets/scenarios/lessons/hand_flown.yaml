# Lesson: a hand-flown drone among governed ones. Drone "pilot" is outside the governor: the
# operator flies it (drag its target, or the gamepad), its reference limited to 0.8 × its stated
# bounds (0.5 m/s, 1 m/s²). It sends no message; the three governed drones treat it as a mover
# with speed bound 0.5 m/s and keep out of its reachable set (docs/theory.md §15). Tubes: with
# spheres the drone in the pilot's way is held by the pair term and touched (§15 Open).
version: 1
name: lesson-hand-flown
description: One drone flown by hand through three governed ones
duration: 40.0
room:
  min: [-2.0, -2.0, 0.0]
  max: [2.0, 2.0, 2.5]
agent_radius: 0.1
governor: {enabled: true, dsm: lyapunov, protocol: tubes, kappa: 1.5}
agents:
  - {name: pilot, position: [-1.5, 0.0, 1.0], hand_flown: {max_speed: 0.5, max_accel: 1.0}}
  - {name: cf2, position: [0.0, 0.0, 1.0]}
  - {name: cf3, position: [0.45, 0.35, 1.0]}
  - {name: cf4, position: [0.4, -0.4, 1.2]}
targets:
  - agent: pilot
    waypoints:
      - {t: 2.0, p: [1.5, 0.0, 1.0]}
      - {t: 10.0, p: [-1.5, 0.3, 1.1]}
      - {t: 17.0, p: [0.0, 0.0, 1.0]}
      - {t: 24.0, p: [-1.5, 0.0, 1.0]}
