# Lesson 2: an infeasible target. The target jumps 3 m at once and then above the ceiling: the
# thrust DSM limits how fast the applied reference may move (a big error would saturate the
# motors), the ceiling term stops it below the ceiling.
version: 1
name: lesson-infeasible-target
description: One drone, a far jump and a target above the ceiling
duration: 30.0
room:
  min: [-2.0, -2.0, 0.0]
  max: [2.0, 2.0, 2.5]
agent_radius: 0.1
governor: {enabled: true, dsm: lyapunov, protocol: spheres, kappa: 1.5}
agents:
  - {name: cf1, position: [-1.5, -1.5, 0.6]}
targets:
  - agent: cf1
    waypoints:
      - {t: 1.0, p: [1.5, 1.5, 1.8]}
      - {t: 7.0, p: [1.5, 1.5, 4.0]}
      - {t: 12.0, p: [-1.5, -1.5, 0.6]}
