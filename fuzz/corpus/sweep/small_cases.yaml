name: cases
description: two labelled cases and a list axis
base: default
scenario:
  planner.algorithm: circle
  physics.engine: kinematic
monte_carlo: 3
fly: true
grid:
  payload:
    - {label: RIS, payload.type: ris, payload.elements: 900}
    - {label: FDR, payload.type: fdr, payload.antennas: 8}
  uav.battery_wh: [2, 3]
plot: {x: uav.battery_wh, curves: payload}
