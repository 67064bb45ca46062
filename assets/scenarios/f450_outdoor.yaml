# Four F450-class quadrotors cross the centre of a large outdoor box, head-on in pairs, and
# come back (the trajectory-tube D-ERG of docs/theory.md §7 on heavier vehicles, §16). f1 and f2
# alone are the head-on pair of two F450s; tests/scenario/test_vehicles.cpp flies both the pair
# and all four.
# Written by hand; format: docs/scenario-format.md. The vehicle preset and its controller
# gains are docs/theory.md §16.3-§16.4; the governor's lengths are scaled to the airframe
# (R_a = 0.35 m, prop tip to prop tip 0.7 m).
version: 1
name: f450_outdoor
duration: 40.0
seed: 1
room: {min: [-20, -20, 0], max: [20, 20, 12]}
agent_radius: 0.35
vehicle: {type: f450}
governor:
  dsm: trajectory
  protocol: tubes
  kappa: 2.5
  rho_max: 1.2
  dsm_length: 0.5
  motor_torque_reserve: 1.5
  eta: 0.2
  zeta_w: 2.0
  delta_w: 0.2
  zeta_a: 1.0
  delta_a: 0.1
  sphere_radius: 1.5
  tube_radius_max: 1.0
  pred_horizon: 3.0
  # The Crazyflie's measured model-gap cover does not apply (docs/robustness.md §5): this
  # margin covers the F450's own gap, measured by tests/sim/test_model_gap.cpp (theory §16.5).
  model_margin_auto: false
  model_margin: 0.16
agents:
  - {name: f1, position: [-8, 0, 4]}
  - {name: f2, position: [8, 0, 4]}
  - {name: f3, position: [0, -8, 4]}
  - {name: f4, position: [0, 8, 4]}
formations:
  - t: 1
    points:
      - [8, 0, 4]
      - [-8, 0, 4]
      - [0, 8, 4]
      - [0, -8, 4]
  - t: 20
    points:
      - [-8, 0, 4]
      - [8, 0, 4]
      - [0, -8, 4]
      - [0, 8, 4]
