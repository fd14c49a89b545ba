# Fig. 6 of the paper: r_min of Algorithm 1 versus FDR antennas A_n for battery capacities
# B_c = 30, 45, 60 Wh, noise "-114 dB" = -84 dBm, L = 750 m.
#
# Same seed as fig5_fdr_trajectories.yaml: its 45 Wh curve uses the same layouts as the
# Algorithm 1 curve of Fig. 5 (bit for bit, see docs/REPRODUCTION.md). The default 10 layouts
# took 6 minutes on 2 cores.
#
#   skyrelay sweep scenarios/paper/fig6_fdr_battery.yaml --out out/fig6
name: fig6_fdr_battery
description: FDR r_min vs A_n for 30/45/60 Wh, Algorithm 1 (paper Fig. 6)
base: default
scenario:
  profile: paper  # every assumption of the paper (power model, its fit flown, no reserve, no acceleration limit)
  payload.type: fdr
  radio.noise_power_dbm: -84
  area.side_m: 750
  planner.algorithm: alg1
  planner.schedule: optimal
monte_carlo: 10
seed: 2024
grid:
  uav.battery_wh: [30, 45, 60]
  payload.antennas: {start: 2, stop: 12, step: 2}
plot:
  figure: fig6
  x: payload.antennas
  curves: uav.battery_wh
  xlabel: "$A_n$"
  ylabel: "$r_\\mathrm{min}$ (Mbit)"
  xlim: [2, 12]
  ylim: [0, 20]
