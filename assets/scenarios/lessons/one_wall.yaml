# Lesson 1: one drone and one wall. The operator target jumps 1 m beyond the +x wall; the wall
# term of the navigation field pushes the applied reference back, the wall DSM shrinks as the
# reference nears the wall, and the drone stops a margin δ_w short of it.
version: 1
name: lesson-one-wall
description: One drone, a target inside the +x wall
duration: 30.0
room:
  min: [-2.0, -2.0, 0.0]
  max: [2.0, 2.0, 2.5]
agent_radius: 0.1
governor: {enabled: true, dsm: lyapunov, protocol: spheres, kappa: 1.5}
agents:
  - {name: cf1, position: [0.0, 0.0, 1.0]}
targets:
  - agent: cf1
    waypoints:
      - {t: 1.0, p: [3.0, 0.0, 1.0]}
      - {t: 8.0, p: [0.0, 0.0, 1.0]}
      - {t: 12.0, p: [0.0, 3.0, 2.0]}
