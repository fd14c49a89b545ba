# Fig. 4 of the paper: r_min versus the number of FDR antennas A_n (A_t = A_r = A_n / 2),
# for L = 750, 500, 250 m, noise "-144 dB" read as dBW = -114 dBm, benchmark TDMA schedule
# ("Benchmark") and the optimised schedule ("Algorithm 1").
#
# Trajectory: hover above the BS. The paper reports that Algorithm 1 "identifies the
# hovering trajectory as the optimal approach for all the examined cases" at this noise
# level (every GN's SNR stays above the threshold), so its curves are hover + schedule.
#
#   skyrelay sweep scenarios/paper/fig4_fdr_antennas.yaml --out out/fig4            # 200 MC
#   skyrelay sweep scenarios/paper/fig4_fdr_antennas.yaml --out out/fig4 --mc 1000  # paper
name: fig4_fdr_antennas
description: FDR r_min vs A_n (paper Fig. 4)
base: default
scenario:
  profile: paper  # every assumption of the paper (power model, its fit flown, no reserve, no acceleration limit)
  payload.type: fdr
  radio.noise_power_dbm: -114
  planner.algorithm: hover
monte_carlo: 200
seed: 2024
grid:
  area.side_m: [750, 500, 250]
  planner.schedule: [benchmark, optimal]
  payload.antennas: {start: 2, stop: 12, step: 2}
plot:
  figure: fig4
  x: payload.antennas
  curves: area.side_m
  style: planner.schedule
  xlabel: "$A_n$"
  ylabel: "$r_\\mathrm{min}$ (Mbit)"
  xlim: [2, 12]
  ylim: [100, 200]
