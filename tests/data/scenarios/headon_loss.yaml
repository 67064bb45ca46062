version: 1
name: headon_loss
duration: 12
seed: 3
agent_radius: 0.1
room: {min: [-5, -1.5, 0], max: [5, 1.5, 2.5]}
channel: {loss: 0.99, timeout: 0.1}
# κ·ρ_max = 3.75 m/s is beyond the measured model-gap envelope (docs/robustness.md §5): this
# counterexample is about the channel, recorded without the model-gap margin.
governor: {dsm: lyapunov, protocol: tubes, kappa: 2.5, rho_max: 1.5, model_margin_auto: false}
agents:
  - {name: a, position: [-4, 0, 1.2]}
  - {name: b, position: [4, 0.0, 1.2]}
targets:
  - {agent: a, waypoints: [{t: 0.1, p: [4.5, 0, 1.2]}]}
  - {agent: b, waypoints: [{t: 0.1, p: [-4.5, 0, 1.2]}]}
