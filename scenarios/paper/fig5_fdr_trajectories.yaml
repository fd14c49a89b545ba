# Fig. 5 of the paper: r_min versus FDR antennas A_n at the higher noise "-114 dB" (read as
# dBW = -84 dBm, MODEL_NOTES.md), L = 750 m, 45 Wh: the circle, rhombus and spiral
# benchmark trajectories with the benchmark TDMA schedule (their size and N searched to
# spend the battery, as the paper describes) against Algorithm 1 (trajectory, schedule and
# N jointly, optimal schedule).
#
# Algorithm 1 takes ~15 s per servable instance (up to 60 s; an unservable layout ends at
# once with PlanError), the benchmarks ~0.05 s: the default 10 layouts took 4.5 minutes on
# 2 cores; --mc 1000 (the paper's count) would take hours.
#
#   skyrelay sweep scenarios/paper/fig5_fdr_trajectories.yaml --out out/fig5
name: fig5_fdr_trajectories
description: FDR r_min vs A_n, benchmark trajectories vs Algorithm 1 (paper Fig. 5)
base: default
scenario:
  profile: paper  # every assumption of the paper (power model, its fit flown, no reserve, no acceleration limit)
  payload.type: fdr
  radio.noise_power_dbm: -84
  area.side_m: 750
  uav.battery_wh: 45
monte_carlo: 10
seed: 2024
grid:
  method:
    - {label: circle, planner.algorithm: circle, planner.schedule: benchmark}
    - {label: rhombus, planner.algorithm: rhombus, planner.schedule: benchmark}
    - {label: spiral, planner.algorithm: spiral, planner.schedule: benchmark}
    - {label: alg1, planner.algorithm: alg1, planner.schedule: optimal}
  payload.antennas: {start: 2, stop: 12, step: 2}
plot:
  figure: fig5
  x: payload.antennas
  curves: method
  xlabel: "$A_n$"
  ylabel: "$r_\\mathrm{min}$ (Mbit)"
  xlim: [2, 12]
  ylim: [0, 13]
