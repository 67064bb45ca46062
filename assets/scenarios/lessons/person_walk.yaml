# Lesson: a person walking through the swarm. Six drones hover in two rows; a person (a capsule
# of radius 0.25 m, 1.8 m tall, speed bound 0.5 m/s) walks through them and back. Each governed
# drone keeps out of the person grown by 0.5 m/s × mover_horizon (docs/theory.md §15), steps
# aside and returns to its target once the person has passed.
version: 1
name: lesson-person-walk
description: A person walks through six hovering drones at its speed bound
duration: 40.0
room:
  min: [-2.0, -2.0, 0.0]
  max: [2.0, 2.0, 2.5]
agent_radius: 0.1
governor: {enabled: true, dsm: lyapunov, protocol: spheres, kappa: 1.5}
agents:
  - {name: cf1, position: [-0.8, -0.5, 1.0]}
  - {name: cf2, position: [0.0, -0.5, 1.2]}
  - {name: cf3, position: [0.8, -0.5, 1.0]}
  - {name: cf4, position: [-0.8, 0.5, 1.2]}
  - {name: cf5, position: [0.0, 0.5, 1.0]}
  - {name: cf6, position: [0.8, 0.5, 1.2]}
movers:
  - name: walker
    radius: 0.25
    height: 1.8
    max_speed: 0.5
    path:
      - {t: 2.0, at: [-1.7, 0.0]}
      - {t: 8.8, at: [1.7, 0.0]}
      - {t: 12.0, at: [1.7, 0.0]}
      - {t: 18.9, at: [-1.7, 0.1]}
