# Lesson 7: a crowd. 27 drones on a 3 x 3 x 3 lattice of 0.6 m turn the cube inside out: each
# flies to the point reflection of its start through the centre (the centre drone stays), so
# every straight path crosses the middle at once (the swap benchmark's room layout, docs/theory.md
# §14, with the target step at t = 1 s). With spheres the conservative balls around the
# references block each other and many drones stall; with tubes (the predicted path) they pass
# closer and the cube arrives in about half the time. Measured numbers: docs/theory.md §14.
version: 1
name: lesson-crowd
description: 27 drones swap through the centre; spheres wait, tubes get through
duration: 40.0
room:
  min: [-2.1, -2.1, 0.0]
  max: [2.1, 2.1, 4.2]
agent_radius: 0.15
governor: {enabled: true, dsm: lyapunov, protocol: spheres, kappa: 1.0}
agents:
  - {name: d1, position: [-0.6, -0.6, 1.5]}
  - {name: d2, position: [0, -0.6, 1.5]}
  - {name: d3, position: [0.6, -0.6, 1.5]}
  - {name: d4, position: [-0.6, 0, 1.5]}
  - {name: d5, position: [0, 0, 1.5]}
  - {name: d6, position: [0.6, 0, 1.5]}
  - {name: d7, position: [-0.6, 0.6, 1.5]}
  - {name: d8, position: [0, 0.6, 1.5]}
  - {name: d9, position: [0.6, 0.6, 1.5]}
  - {name: d10, position: [-0.6, -0.6, 2.1]}
  - {name: d11, position: [0, -0.6, 2.1]}
  - {name: d12, position: [0.6, -0.6, 2.1]}
  - {name: d13, position: [-0.6, 0, 2.1]}
  - {name: d14, position: [0, 0, 2.1]}
  - {name: d15, position: [0.6, 0, 2.1]}
  - {name: d16, position: [-0.6, 0.6, 2.1]}
  - {name: d17, position: [0, 0.6, 2.1]}
  - {name: d18, position: [0.6, 0.6, 2.1]}
  - {name: d19, position: [-0.6, -0.6, 2.7]}
  - {name: d20, position: [0, -0.6, 2.7]}
  - {name: d21, position: [0.6, -0.6, 2.7]}
  - {name: d22, position: [-0.6, 0, 2.7]}
  - {name: d23, position: [0, 0, 2.7]}
  - {name: d24, position: [0.6, 0, 2.7]}
  - {name: d25, position: [-0.6, 0.6, 2.7]}
  - {name: d26, position: [0, 0.6, 2.7]}
  - {name: d27, position: [0.6, 0.6, 2.7]}
formations:
  - t: 1.0
    points:
      - [0.6, 0.6, 2.7]
      - [0, 0.6, 2.7]
      - [-0.6, 0.6, 2.7]
      - [0.6, 0, 2.7]
      - [0, 0, 2.7]
      - [-0.6, 0, 2.7]
      - [0.6, -0.6, 2.7]
      - [0, -0.6, 2.7]
      - [-0.6, -0.6, 2.7]
      - [0.6, 0.6, 2.1]
      - [0, 0.6, 2.1]
      - [-0.6, 0.6, 2.1]
      - [0.6, 0, 2.1]
      - [0, 0, 2.1]
      - [-0.6, 0, 2.1]
      - [0.6, -0.6, 2.1]
      - [0, -0.6, 2.1]
      - [-0.6, -0.6, 2.1]
      - [0.6, 0.6, 1.5]
      - [0, 0.6, 1.5]
      - [-0.6, 0.6, 1.5]
      - [0.6, 0, 1.5]
      - [0, 0, 1.5]
      - [-0.6, 0, 1.5]
      - [0.6, -0.6, 1.5]
      - [0, -0.6, 1.5]
      - [-0.6, -0.6, 1.5]
