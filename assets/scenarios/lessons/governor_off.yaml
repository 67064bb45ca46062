# Lesson 6: the governor switched off. Direct mode: the controller tracks the operator target
# itself. The crossing targets make the drones collide and fly into the wall; switch the
# governor on (G) and reset (Backspace) to see the same targets flown safely.
version: 1
name: lesson-governor-off
description: Crossing targets and a wall target in direct mode
duration: 30.0
room:
  min: [-2.0, -2.0, 0.0]
  max: [2.0, 2.0, 2.5]
agent_radius: 0.1
governor: {enabled: false, dsm: lyapunov, protocol: spheres, kappa: 1.5}
agents:
  - {name: cf1, position: [-1.0, 0.0, 1.0]}
  - {name: cf2, position: [1.0, 0.0, 1.0]}
  - {name: cf3, position: [0.0, 1.0, 1.0]}
formations:
  - t: 1.0
    points: [[1.0, 0.0, 1.0], [-1.0, 0.0, 1.0], [0.0, 2.6, 1.0]]
