physics:
  power: table_fit
  gains: manual
  gain_position_1ps2: 4
  gain_velocity_1ps: 3.6
  gain_integral_1ps3: 0.5
  gain_attitude_1ps2: 144
  gain_rate_1ps: 16.8
uav:
  vehicle: mn505s
  motor: {c1_w_per_kg2: 5, c2_w_per_kg: 60, c3_w: 10}
