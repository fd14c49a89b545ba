# What the ideal-link assumption costs (docs/RADIO.md): r_min planned with the paper's ideal
# link against r_min flown with links from the flown pose (radio.attitude_aware) in the Bullet
# rigid-body flight, versus the mean wind speed.
#
# Hover above the BS (Remark 2's optimum for the RIS) with the optimal schedule, L = 250 m (GNs
# within 61 degrees of nadir), noise -114 dBm (Figs. 3-4). The RIS panel faces down, element
# pattern cos^3 with its lossless gain 8 (Tang et al. 2021), phases aligned once per slot at the
# plan's level pose (the paper's assumption) or re-aligned at every step. The FDR carries
# patch-like cos^1 antennas facing down. physics.power: table_fit flies the paper's power model
# like for like (every flight lasts its planned N slots), with uav.drag_coefficient = 0.24: a
# horizontal drag area C_d A_UAV = 0.06 m^2, the frame drag area of the vehicle files, so the
# vehicle tilts by arctan(drag / weight) as a real frame does (the paper's C_d = 0.005 would
# give 0.2 degrees at 15 m/s).
#
#   scripts/study-attitude-wind                 # 20 Monte Carlo layouts, ~15 min on 2 cores
#   skyrelay sweep scenarios/studies/attitude_wind.yaml --out out/attitude_wind --jobs 2
#   tools/plot out/attitude_wind/sweep.h5 --out docs/img --table
name: attitude_wind
description: r_min planned (ideal link) vs flown (attitude-aware, Bullet) vs wind speed
base: default
scenario:
  radio.noise_power_dbm: -114
  area.side_m: 250
  planner.algorithm: hover
  planner.schedule: optimal
  physics.engine: bullet
  physics.power: table_fit
  physics.log_rate_hz: 10
  uav.drag_coefficient: 0.24
  radio.attitude_aware: true
  render.enabled: false
monte_carlo: 20
seed: 2026
fly: true
grid:
  payload:
    - {label: RIS M=1000, payload.type: ris, payload.elements: 1000}
    - {label: RIS M=1300, payload.type: ris, payload.elements: 1300}
    - {label: RIS M=1600, payload.type: ris, payload.elements: 1600}
    - {label: FDR A_n=12, payload.type: fdr, payload.antennas: 12, radio.fdr.pattern: cos_q}
  radio.ris.phase_tracking: [slot, step]
  environment.wind_speed_mps: [0, 3, 6, 9, 12, 15]
plot:
  kind: planned_flown
  x: environment.wind_speed_mps
  panels: payload
  style: radio.ris.phase_tracking
  xlabel: "mean wind speed (m/s)"
  ylabel: "$r_\\mathrm{min}$ (Mbit)"
