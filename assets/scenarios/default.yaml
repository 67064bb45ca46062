# The default derg scenario: four Crazyflies in a wall-confined 4 m x 4 m x 2.5 m room, as in the
# human-swarm teleoperation experiment. The operator's targets are deliberately infeasible: into
# the walls and through the ceiling, through each other, all onto one point, and far across the
# room in one jump. The governor must keep every drone safe throughout.
# Format: docs/scenario-format.md.
version: 1
name: default
description: Four Crazyflies, teleoperation room, infeasible operator targets
duration: 28.0          # s
seed: 1

room:
  min: [-2.0, -2.0, 0.0]   # m
  max: [2.0, 2.0, 2.5]     # m

agent_radius: 0.1        # m
rates:
  physics: 1000          # Hz
  control: 500           # Hz (governor and controller)

governor:
  enabled: true
  dsm: optimal_lyapunov   # optimally aligned level sets (docs/theory.md §3.3)
  protocol: tubes         # adaptive trajectory tubes (§7)
  kappa: 1.5             # m/s

# The drones start on the floor and take off to 0.8 m at t = 0.
agents:
  - {name: cf1, position: [0.5, 0.5, 0.0], landed: true}
  - {name: cf2, position: [-0.5, 0.5, 0.0], landed: true}
  - {name: cf3, position: [-0.5, -0.5, 0.0], landed: true}
  - {name: cf4, position: [0.5, -0.5, 0.0], landed: true}
takeoff:
  height: 0.8            # m above the floor
  time: 0.0              # s

# Operator targets, one point per agent (cf1..cf4) at each time.
formations:
  # Swap diagonally: every straight path crosses the centre.
  - t: 4.0
    points: [[-0.5, -0.5, 1.0], [0.5, -0.5, 1.0], [0.5, 0.5, 1.0], [-0.5, 0.5, 1.0]]
  # Into the walls and through the ceiling.
  - t: 9.0
    points: [[3.0, 0.5, 1.0], [-0.5, 3.0, 1.2], [-3.0, -0.5, 1.4], [0.5, -0.5, 3.5]]
  # All four onto the same point.
  - t: 14.0
    points: [[0.0, 0.0, 1.2], [0.0, 0.0, 1.2], [0.0, 0.0, 1.2], [0.0, 0.0, 1.2]]
  # Far and fast: across the room into the opposite corners, one jump.
  - t: 19.0
    points: [[-1.9, -1.9, 2.4], [1.9, -1.9, 0.2], [1.9, 1.9, 2.4], [-1.9, 1.9, 0.2]]
  # Back above the take-off spots.
  - t: 24.0
    points: [[0.5, 0.5, 0.8], [-0.5, 0.5, 0.8], [-0.5, -0.5, 0.8], [0.5, -0.5, 0.8]]

outputs:
  log_rate: 50           # Hz
  settle_tolerance: 0.05 # m
