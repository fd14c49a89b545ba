monte_carlo: 2
grid:
  payload.antennas: [2]
  payload.antennas: [4]
  radio.noise_power_dbm: {start: -1e300, stop: 1e300, step: 1e-300}
