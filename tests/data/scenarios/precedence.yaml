version: 1
duration: 1.0
crazyflies: {file: precedence_crazyflies.yaml}
agents:
  - {name: extra, position: [0, -1, 1]}
