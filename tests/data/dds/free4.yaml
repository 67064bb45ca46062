# Four hovering drones each move to the next corner of their square, fixed spheres, lossless
# channel: the free-running DDS test (docs/dds.md) checks arrival and zero violations with the
# delays and losses DDS produces on the wall clock.
version: 1
name: dds_free4
duration: 5.0
seed: 9
agent_radius: 0.1
governor: {dsm: optimal_lyapunov, protocol: spheres, kappa: 1.5}
agents:
  - {name: cf1, position: [0.4, 0.4, 1.0]}
  - {name: cf2, position: [-0.4, 0.4, 1.0]}
  - {name: cf3, position: [-0.4, -0.4, 1.0]}
  - {name: cf4, position: [0.4, -0.4, 1.0]}
formations:
  - t: 0.2
    points: [[-0.4, 0.4, 1.0], [-0.4, -0.4, 1.0], [0.4, -0.4, 1.0], [0.4, 0.4, 1.0]]
