# What planner.attitude_aware buys (docs/RADIO.md): the planner prices the steady-flight tilt
# (drag in the mean wind) in the attitude-aware link, so the schedule knows each GN's real rate
# and the RIS phases of every slot are aligned for the tilted panel. Same setting as
# attitude_wind.yaml (hover, L = 250 m, -114 dBm, table_fit with a 0.06 m^2 drag area), phases
# aligned once per slot, flown in the Bullet rigid body with links from the flown pose.
#
#   scripts/study-attitude-wind                 # runs this study too
#   skyrelay sweep scenarios/studies/attitude_planner.yaml --out out/attitude_planner --jobs 2
#   tools/plot out/attitude_planner/sweep.h5 --out docs/img --table
name: attitude_planner
description: flown r_min with the ideal-link planner vs the tilt-aware planner, vs wind speed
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
  radio.ris.phase_tracking: slot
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
  planner.attitude_aware: [false, true]
  environment.wind_speed_mps: [0, 3, 6, 9, 12, 15]
plot:
  kind: planned_flown
  x: environment.wind_speed_mps
  panels: payload
  style: planner.attitude_aware
  xlabel: "mean wind speed (m/s)"
  ylabel: "$r_\\mathrm{min}$ (Mbit)"
