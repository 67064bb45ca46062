# Loads the unchanged Crazyswarm2 crazyflies.yaml (tests/data/crazyswarm2, MIT licence).
version: 1
duration: 2.0
crazyflies: ../crazyswarm2/crazyflies.yaml
