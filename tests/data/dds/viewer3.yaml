# Three hovering drones and no script: the swarm the viewer tests (tests/dds/test_dds_viewer.cpp,
# tests/gui/test_gui_viewer.cpp) watch and steer over DDS (docs/dds.md "The GUI as a viewer").
version: 1
name: dds_viewer3
duration: 5.0
seed: 3
agent_radius: 0.1
governor: {dsm: optimal_lyapunov, protocol: spheres, kappa: 1.5}
agents:
  - {name: cf1, position: [-0.8, 0.0, 1.0]}
  - {name: cf2, position: [0.8, 0.0, 1.0]}
  - {name: cf3, position: [0.0, 0.8, 1.0]}
