# Two fully actuated hexrotors with tilted propellers are sent to far targets at once: without
# the governor their rotors saturate; the D-ERG keeps every rotor inside its limits, so the
# feedback-linearised loop stays exactly the linear model it certifies (docs/theory.md §16.2).
# Written by hand; format: docs/scenario-format.md. Vehicle preset and gains: §16.3-§16.4.
version: 1
name: hexrotor
duration: 36.0
seed: 1
room: {min: [-6, -4, 0], max: [6, 4, 4]}
agent_radius: 0.4
vehicle: {type: hexrotor}
governor:
  dsm: trajectory
  protocol: tubes
  kappa: 2.5
  rho_max: 1.5
  dsm_length: 0.3
  motor_torque_reserve: 0.3
  eta: 0.1
  zeta_w: 0.5
  delta_w: 0.1
  zeta_a: 0.6
  delta_a: 0.05
  sphere_radius: 1.0
  tube_radius_max: 0.8
  # The Crazyflie's measured model-gap cover does not apply (docs/robustness.md §5); the
  # hexrotor's gap is below 5 mm while no rotor saturates (theory §16.5), 1.5 x that here.
  model_margin_auto: false
  model_margin: 0.008
agents:
  - {name: h1, position: [-4, 0.3, 1.5]}
  - {name: h2, position: [4, -0.3, 1.5]}
formations:
  - t: 0.5
    points:
      - [4.5, 0, 2.5]
      - [-4.5, 0, 1.0]
  - t: 14
    points:
      - [-4.5, 2.5, 1.0]
      - [4.5, -2.5, 3.0]
  - t: 26
    points:
      - [0, 1.5, 3.0]
      - [0, -1.5, 1.0]
