# Remark 2 / Fig. 3 check: Algorithm 1 (initial trajectory: the best of hover, circle,
# rhombus, spiral) on the RIS at -114 dBm, against hover + optimal schedule. The paper says
# Algorithm 1 returns hover; if so r_min(alg1) == r_min(hover) up to the SCA tolerance.
# A subset of Fig. 3's grid (3 element counts), a few layouts: Algorithm 1 costs seconds.
#
#   skyrelay sweep scenarios/paper/fig3_remark2_check.yaml --out out/fig3_remark2
name: fig3_remark2_check
description: Remark 2 (hover optimal for the RIS) checked with Algorithm 1
base: default
scenario:
  profile: paper  # every assumption of the paper (power model, its fit flown, no reserve, no acceleration limit)
  payload.type: ris
  radio.noise_power_dbm: -114
  planner.schedule: optimal
monte_carlo: 5
seed: 2024
grid:
  area.side_m: [750, 500, 250]
  payload.elements: [600, 1100, 1600]
  planner.algorithm: [hover, alg1]
plot:
  figure: fig3_remark2
  x: payload.elements
  curves: area.side_m
  style: planner.algorithm
  xlabel: "$M$"
  ylabel: "$r_\\mathrm{min}$ (Mbit)"
