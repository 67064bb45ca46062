# The step scenario: one Crazyflie hovering in the empty 4 m x 4 m x 2.5 m room is commanded a
# 2 m step along x at t = 0.5 s. Used to compare the arrival of the DSMs (docs/theory.md §3.4).
version: 1
name: step2m
duration: 8
seed: 1
agent_radius: 0.1
room: {min: [-2, -2, 0], max: [2, 2, 2.5]}
governor: {dsm: optimal_lyapunov, protocol: tubes, kappa: 1.5}
agents:
  - {name: cf1, position: [-1, 0, 1]}
targets:
  - {agent: cf1, waypoints: [{t: 0.5, p: [1, 0, 1]}]}
