# Fig. 2 of the paper: the benchmark trajectories (circle, rhombus, spiral) on one GN
# layout. The paper draws the shapes at their nominal sizes (circle radius L/2, rhombus
# side L sqrt(2)/2, spiral r = L theta / (12 pi)); the plot draws those dashed and, solid,
# the battery-feasible trajectory the planner actually flies for each (size and N
# searched to spend the 45 Wh battery, benchmark TDMA schedule), FDR, A_n = 12, -84 dBm.
#
#   skyrelay sweep scenarios/paper/fig2_benchmark_trajectories.yaml --out out/fig2
name: fig2_benchmark_trajectories
description: Benchmark trajectories on one layout (paper Fig. 2)
base: default
scenario:
  profile: paper  # every assumption of the paper (power model, its fit flown, no reserve, no acceleration limit)
  payload.type: fdr
  payload.antennas: 12
  radio.noise_power_dbm: -84
  area.side_m: 750
  planner.schedule: benchmark
monte_carlo: 1
seed: 2024
grid:
  planner.algorithm: [circle, rhombus, spiral]
record: [layout, trajectory, gn_bits]
plot:
  figure: fig2
  kind: trajectories
  panels: planner.algorithm
  nominal: true
