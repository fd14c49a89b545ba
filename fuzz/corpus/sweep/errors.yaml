monte_carlo: 2
grids:
  payload.antennas: [2]
base: missing.yaml
seed: -5
