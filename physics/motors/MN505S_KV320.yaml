# Electrical power of one T-MOTOR MN505-S KV320 motor (with ESC and propeller) versus its thrust.
# Read by skyrelay::physics::load_motor_curve(); columns used: thrust_n, power_w.
name: MN505S_KV320
source: >
  Per-motor share of the thrust-power fit of Tyrovolas et al., "Energy-aware Trajectory
  Optimization for UAV-mounted RIS and Full-duplex Relay", IEEE IoT Journal 2024, eq. (17)
  and Table I (T-MOTOR MN505-S KV320: C1, C2, C3 = 4, 86, -21.2),
  as used for the UAV-mounted RIS (the heavier payload) in the paper:
  P_motor(T) = (C1 (4T/g)^2 + C2 (4T/g) + C3) / 4 with T the thrust of one motor in N and
  g = 9.8 m/s^2. Not a datasheet curve.
notes: >
  The fit is negative below a total weight of 0.2437 kg (0.061 kg-force per motor); the
  loader clamps power at 0 W there. That range is never flown (hover needs 0.8-2 kg-force per motor).
  Table from 0 to T_max/4 = 4.25 kg-force (T_max = 17 kg-force total) in 0.25 kg-force steps.
  The loader interpolates with a cubic Hermite whose node slopes come from the parabola
  through each node and its neighbours; that is exact for a quadratic, so the table gives
  back the fit to rounding (< 1e-9 W; piecewise-linear would be off by up to
  C1 (0.25 kg)^2 = 0.25 W per motor at mid-interval).
paper_fit:
  c1_w_per_kg2: 4
  c2_w_per_kg: 86
  c3_w: -21.2
  gravity_mps2: 9.8
  rotors: 4
table:
  - {thrust_kgf: 0.00, thrust_n: 0.0, power_w: -5.3}
  - {thrust_kgf: 0.25, thrust_n: 2.45, power_w: 17.2}
  - {thrust_kgf: 0.50, thrust_n: 4.9, power_w: 41.7}
  - {thrust_kgf: 0.75, thrust_n: 7.35, power_w: 68.2}
  - {thrust_kgf: 1.00, thrust_n: 9.8, power_w: 96.7}
  - {thrust_kgf: 1.25, thrust_n: 12.25, power_w: 127.2}
  - {thrust_kgf: 1.50, thrust_n: 14.7, power_w: 159.7}
  - {thrust_kgf: 1.75, thrust_n: 17.15, power_w: 194.2}
  - {thrust_kgf: 2.00, thrust_n: 19.6, power_w: 230.7}
  - {thrust_kgf: 2.25, thrust_n: 22.05, power_w: 269.2}
  - {thrust_kgf: 2.50, thrust_n: 24.5, power_w: 309.7}
  - {thrust_kgf: 2.75, thrust_n: 26.95, power_w: 352.2}
  - {thrust_kgf: 3.00, thrust_n: 29.4, power_w: 396.7}
  - {thrust_kgf: 3.25, thrust_n: 31.85, power_w: 443.2}
  - {thrust_kgf: 3.50, thrust_n: 34.3, power_w: 491.7}
  - {thrust_kgf: 3.75, thrust_n: 36.75, power_w: 542.2}
  - {thrust_kgf: 4.00, thrust_n: 39.2, power_w: 594.7}
  - {thrust_kgf: 4.25, thrust_n: 41.65, power_w: 649.2}
