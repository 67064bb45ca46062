# Two named Crazyflies hovering with no script: the viewer test steers one of them through the
# bridge's derg_target topic (docs/dds.md "The GUI on the bridge").
version: 1
name: dds_crazyswarm_view
duration: 5.0
seed: 3
agent_radius: 0.1
governor: {dsm: optimal_lyapunov, protocol: tubes, kappa: 1.5}
agents:
  - {name: cf1, position: [0.4, 0.0, 1.0]}
  - {name: cf2, position: [-0.4, 0.0, 1.0]}
