# Lesson 3: two drones head-on. Each target is the other drone's start: the straight paths
# collide. The agent repulsion keeps the reference spheres apart and the circulation term (same
# turning sense for everyone) lets them slide past each other instead of stalling.
version: 1
name: lesson-head-on
description: Two drones swap places on one line
duration: 30.0
room:
  min: [-2.0, -2.0, 0.0]
  max: [2.0, 2.0, 2.5]
agent_radius: 0.1
governor: {enabled: true, dsm: lyapunov, protocol: spheres, kappa: 1.5}
agents:
  - {name: cf1, position: [-1.2, 0.0, 1.0]}
  - {name: cf2, position: [1.2, 0.0, 1.0]}
formations:
  - t: 1.0
    points: [[1.2, 0.0, 1.0], [-1.2, 0.0, 1.0]]
  - t: 10.0
    points: [[-1.2, 0.0, 1.0], [1.2, 0.0, 1.0]]
  - t: 19.0
    points: [[1.2, 0.0, 1.0], [-1.2, 0.0, 1.0]]
