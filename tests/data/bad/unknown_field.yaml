# Invalid on purpose: governor.kapa is misspelt (used by the CLI tests).
version: 1
agents:
  - {name: a, position: [0, 0, 1]}
governor:
  kapa: 1.0
