# Four hovering drones 0.44 m apart swap diagonally through the centre, adaptive tubes, lossless
# channel (docs/dds.md, lock-step tests). 0.44 m apart, so that a pair comes within 0.5 m (the
# nearest-neighbour column the tests ask for) with the margins of docs/robustness.md §5.
version: 1
name: dds_tubes4
duration: 2.0
seed: 7
agent_radius: 0.1
governor: {dsm: optimal_lyapunov, protocol: tubes, kappa: 1.5}
agents:
  - {name: cf1, position: [0.22, 0.22, 1.0]}
  - {name: cf2, position: [-0.22, 0.22, 1.0]}
  - {name: cf3, position: [-0.22, -0.22, 1.0]}
  - {name: cf4, position: [0.22, -0.22, 1.0]}
formations:
  - t: 0.1
    points: [[-0.22, -0.22, 1.0], [0.22, -0.22, 1.0], [0.22, 0.22, 1.0], [-0.22, 0.22, 1.0]]
