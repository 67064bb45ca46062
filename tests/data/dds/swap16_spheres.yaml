# Antipodal swap of 16 drones on a ring of radius 1.2 m (neighbours 0.47 m apart), spheres
# (docs/dds.md, lock-step tests with 16 agent processes).
version: 1
name: dds_swap16_spheres
duration: 1.0
seed: 16
room: {min: [-2, -2, 0], max: [2, 2, 2.5]}
agent_radius: 0.1
governor: {protocol: spheres}
agents:
  - {name: cf1, position: [1.2, 0.0, 1.2]}
  - {name: cf2, position: [1.109, 0.459, 1.2]}
  - {name: cf3, position: [0.849, 0.849, 1.2]}
  - {name: cf4, position: [0.459, 1.109, 1.2]}
  - {name: cf5, position: [0.0, 1.2, 1.2]}
  - {name: cf6, position: [-0.459, 1.109, 1.2]}
  - {name: cf7, position: [-0.849, 0.849, 1.2]}
  - {name: cf8, position: [-1.109, 0.459, 1.2]}
  - {name: cf9, position: [-1.2, 0.0, 1.2]}
  - {name: cf10, position: [-1.109, -0.459, 1.2]}
  - {name: cf11, position: [-0.849, -0.849, 1.2]}
  - {name: cf12, position: [-0.459, -1.109, 1.2]}
  - {name: cf13, position: [-0.0, -1.2, 1.2]}
  - {name: cf14, position: [0.459, -1.109, 1.2]}
  - {name: cf15, position: [0.849, -0.849, 1.2]}
  - {name: cf16, position: [1.109, -0.459, 1.2]}
formations:
  - t: 0.05
    points:
      - [-1.2, 0.0, 1.2]
      - [-1.109, -0.459, 1.2]
      - [-0.849, -0.849, 1.2]
      - [-0.459, -1.109, 1.2]
      - [-0.0, -1.2, 1.2]
      - [0.459, -1.109, 1.2]
      - [0.849, -0.849, 1.2]
      - [1.109, -0.459, 1.2]
      - [1.2, 0.0, 1.2]
      - [1.109, 0.459, 1.2]
      - [0.849, 0.849, 1.2]
      - [0.459, 1.109, 1.2]
      - [0.0, 1.2, 1.2]
      - [-0.459, 1.109, 1.2]
      - [-0.849, 0.849, 1.2]
      - [-1.109, 0.459, 1.2]
