,seed: 7
payload: {type: ris, elements: 1000}
radio:
  noise_power_dbm: ­114
ground_nodes:
  positions_m: [[100, 50], [-200, ±20], [30, -300]]
planner: {algorithm: circle, schedule: benchmark}
physics: {engine: kinematic, log_rate_hz: 1}
render: {enabled: false}
