# Fig. 7 of the paper: Algorithm 1's optimal trajectory for one GN layout and battery
# capacities B_c = 30, 45, 60 Wh (FDR, A_n = 12, noise -84 dBm, L = 750 m).
# One layout (Monte Carlo index 0 of the seed below; the paper's layout is not published,
# so ours differs and so does the shape of the trajectory); trajectories and the layout
# are recorded in sweep.h5.
#
#   skyrelay sweep scenarios/paper/fig7_optimal_trajectories.yaml --out out/fig7
name: fig7_optimal_trajectories
description: Algorithm 1 trajectories for 30/45/60 Wh on one layout (paper Fig. 7)
base: default
scenario:
  profile: paper  # every assumption of the paper (power model, its fit flown, no reserve, no acceleration limit)
  payload.type: fdr
  payload.antennas: 12
  radio.noise_power_dbm: -84
  area.side_m: 750
  planner.algorithm: alg1
  planner.schedule: optimal
monte_carlo: 1
seed: 2024
grid:
  uav.battery_wh: [30, 45, 60]
record: [layout, trajectory, gn_bits]
plot:
  figure: fig7
  kind: trajectories
  panels: uav.battery_wh
