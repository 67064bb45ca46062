# Lesson 4: the DSM types compared. One drone repeats the same 2 m jump every 6 s; the GUI runs
# four copies in a 2 x 2 grid (traditional, optimally aligned Lyapunov, trajectory, invariance) to
# compare how fast the applied reference is allowed to move and how long the drone takes to settle.
version: 1
name: lesson-dsm-compare
description: The same jump with the Lyapunov, optimally aligned, trajectory and invariance DSMs
duration: 60.0
room:
  min: [-2.0, -2.0, 0.0]
  max: [2.0, 2.0, 2.5]
agent_radius: 0.1
governor: {enabled: true, dsm: lyapunov, protocol: tubes, kappa: 1.5}
agents:
  - {name: cf1, position: [-1.0, 0.0, 1.0]}
targets:
  - agent: cf1
    waypoints:
      - {t: 1.0, p: [1.0, 0.0, 1.0]}
      - {t: 7.0, p: [-1.0, 0.0, 1.0]}
      - {t: 13.0, p: [1.0, 0.0, 1.0]}
      - {t: 19.0, p: [-1.0, 0.0, 1.0]}
      - {t: 25.0, p: [1.0, 0.0, 1.0]}
      - {t: 31.0, p: [-1.0, 0.0, 1.0]}
      - {t: 37.0, p: [1.0, 0.0, 1.0]}
      - {t: 43.0, p: [-1.0, 0.0, 1.0]}
