# Fig. 3 of the paper: r_min versus the number of RIS elements M, for L = 750, 500, 250 m,
# noise "-144 dB" read as dBW = -114 dBm (MODEL_NOTES.md), benchmark TDMA schedule
# ("Benchmark", dashed) and the optimised schedule ("Algorithm 1", solid).
#
# Trajectory: hover above the BS for both curves. Remark 2 shows hover optimal for the
# RIS when q[1] is the BS, and the paper reports that Algorithm 1 returns hover here, so
# its "Algorithm 1" curve is the optimal schedule on the hover trajectory. That claim is
# checked separately by fig3_remark2_check.yaml (Algorithm 1 from every initial trajectory).
#
#   skyrelay sweep scenarios/paper/fig3_ris_elements.yaml --out out/fig3            # 200 MC
#   skyrelay sweep scenarios/paper/fig3_ris_elements.yaml --out out/fig3 --mc 1000  # paper
#   tools/plot out/fig3/sweep.h5 --out docs/img
name: fig3_ris_elements
description: RIS r_min vs M (paper Fig. 3)
base: default
scenario:
  profile: paper  # every assumption of the paper (power model, its fit flown, no reserve, no acceleration limit)
  payload.type: ris
  radio.noise_power_dbm: -114
  planner.algorithm: hover
monte_carlo: 200
seed: 2024
grid:
  area.side_m: [750, 500, 250]
  planner.schedule: [benchmark, optimal]
  payload.elements: {start: 600, stop: 1600, step: 50}
plot:
  figure: fig3
  x: payload.elements
  curves: area.side_m
  style: planner.schedule
  xlabel: "$M$"
  ylabel: "$r_\\mathrm{min}$ (Mbit)"
  xlim: [600, 1600]
  ylim: [0, 100]
