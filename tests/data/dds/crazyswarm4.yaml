# Four named Crazyflies hovering, each sent to the next corner of their square (docs/dds.md
# "Crazyswarm2"): the Crazyswarm2 bridge test flies them in a stand-in server through
# rt/poses and rt/NAME/cmd_position.
version: 1
name: dds_crazyswarm4
duration: 4.0
seed: 3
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
