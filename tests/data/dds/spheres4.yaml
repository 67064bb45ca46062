# Four drones take off from the floor and swap diagonally, fixed spheres, on a lossy, delayed
# channel with measurement noise: the DDS lock-step tests (docs/dds.md) compare a run of this over
# separate processes with `derg run`, which exercises the delivery filter, the delay, the memory
# of heard neighbours, the noise draws and the floor logic.
version: 1
name: dds_spheres4
duration: 2.0
seed: 5
agent_radius: 0.1
noise: {position_std: 0.002, velocity_std: 0.01}
channel: {loss: 0.3, delay: 0.004, timeout: 0.1}
governor: {dsm: optimal_lyapunov, protocol: spheres, kappa: 1.5}
agents:
  - {name: cf1, position: [0.2, 0.2, 0.0], landed: true}
  - {name: cf2, position: [-0.2, 0.2, 0.0], landed: true}
  - {name: cf3, position: [-0.2, -0.2, 0.0], landed: true}
  - {name: cf4, position: [0.2, -0.2, 0.0], landed: true}
takeoff: {height: 0.8, time: 0.0}
formations:
  - t: 0.6
    points: [[-0.2, -0.2, 1.0], [0.2, -0.2, 1.0], [0.2, 0.2, 1.0], [-0.2, 0.2, 1.0]]
