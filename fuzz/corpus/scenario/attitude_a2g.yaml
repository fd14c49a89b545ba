radio:
  attitude_aware: true
  channel: air_to_ground
  a2g: {environment: urban, rician_k_db: 10}
  ris: {rows: 20, phase_tracking: step, mount_rpy_deg: [180, 0, 0]}
  fdr: {pattern: cos_q, pattern_q: 1, boresight_body: [0, 0, -1]}
planner:
  attitude_aware: true
  sca: {rate_bound: exact, relay_power: tracking}
environment: {turbulence: true, wind_speed_mps: 5, wind_direction_deg: 45}
