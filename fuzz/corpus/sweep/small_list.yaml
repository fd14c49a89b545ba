monte_carlo: 2
grid:
  payload.antennas: [2, 4]
