version: 1
name: headon_loss
duration: 12
seed: 3
agent_radius: 0.1
room: {min: [-5, -1.5, 0], max: [5, 1.5, 2.5]}
channel: {loss: 0.99, timeout: 0.1}
governor: {dsm: lyapunov, protocol: tubes, kappa: 2.5, rho_max: 1.5}
agents:
  - {name: a, position: [-4, 0, 1.2]}
  - {name: b, position: [4, 0.0, 1.2]}
targets:
  - {agent: a, waypoints: [{t: 0.1, p: [4.5, 0, 1.2]}]}
  - {agent: b, waypoints: [{t: 0.1, p: [-4.5, 0, 1.2]}]}
