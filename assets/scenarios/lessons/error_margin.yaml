# Lesson 8: what a measurement-error margin costs. Every drone's measured state is off by the
# bound (0.06 m, 0.1 m/s) in the worst direction at every step (noise.mode: adversarial: the
# measurement pushed away from the nearest wall or drone, so the controller carries the body
# towards it, docs/robustness.md §4). `wall` is dragged into the +x wall; `mover` is sent onto
# `holder`, which holds its place (alpha_a: 0, no circulation: the mover stops in front of it);
# `traveller` flies a plain 3 m move. The lesson starts with the margin off
# (error_position = error_velocity = 0): the wall drone's body enters the wall and the pair
# touch. With the margin on (the lesson's button, or the governor panel's sliders) every body
# keeps clear, the references stand farther off and the traveller arrives later. Measured
# numbers: docs/robustness.md §4. Settling counts within 0.2 m: the error alone holds a body up
# to ε_p + (k_d/k_p)·ε_v ≈ 0.12 m off its reference. The model-gap cover (on by default,
# docs/robustness.md §5) is off here, so that the measurement error's margin is all that differs.
version: 1
name: lesson-error-margin
description: Adversarial measurement error at the bound, without and with the margin
duration: 20.0
room:
  min: [-2.0, -2.0, 0.0]
  max: [2.0, 2.0, 2.5]
agent_radius: 0.1
noise: {mode: adversarial, position_bound: 0.06, velocity_bound: 0.1}
governor: {enabled: true, dsm: lyapunov, protocol: spheres, kappa: 1.5, alpha_a: 0, error_position: 0, error_velocity: 0, model_margin_auto: false}
outputs: {settle_tolerance: 0.2}
agents:
  - {name: wall, position: [0.5, -1.2, 1.2]}
  - {name: mover, position: [-1.5, 0.4, 1.2]}
  - {name: holder, position: [0.5, 0.4, 1.2]}
  - {name: traveller, position: [-1.4, 1.5, 1.0]}
targets:
  - {agent: wall, waypoints: [{t: 1.0, p: [4.0, -1.2, 1.2]}]}
  - {agent: mover, waypoints: [{t: 1.0, p: [0.5, 0.4, 1.2]}]}
  - {agent: holder, waypoints: [{t: 1.0, p: [0.5, 0.4, 1.2]}]}
  - {agent: traveller, waypoints: [{t: 1.0, p: [1.4, 1.5, 1.8]}]}
