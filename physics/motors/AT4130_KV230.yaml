# Electrical power of one T-MOTOR AT4130 KV230 motor (with ESC and propeller) versus its thrust.
# Read by skyrelay::physics::load_motor_curve(); columns used: thrust_n, power_w.
name: AT4130_KV230
source: >
  Per-motor share of the thrust-power fit of Tyrovolas et al., "Energy-aware Trajectory
  Optimization for UAV-mounted RIS and Full-duplex Relay", IEEE IoT Journal 2024, eq. (17)
  and Table I (T-MOTOR AT4130 KV230: C1, C2, C3 = 10.5, -46, 744),
  as used for the UAV-mounted FDR (the lighter payload) in the paper:
  P_motor(T) = (C1 (4T/g)^2 + C2 (4T/g) + C3) / 4 with T the thrust of one motor in N and
  g = 9.8 m/s^2. Not a datasheet curve.
notes: >
  The fit has a large constant, 744 W for all four motors (186 W per motor) at zero thrust,
  and a minimum at 2.19 kg total (0.548 kg-force per motor). It is kept exactly as the paper gives
  it: this file reproduces the paper, not a datasheet.
  Table from 0 to T_max/4 = 4.25 kg-force (T_max = 17 kg-force total) in 0.25 kg-force steps.
  The loader interpolates with a cubic Hermite whose node slopes come from the parabola
  through each node and its neighbours; that is exact for a quadratic, so the table gives
  back the fit to rounding (< 1e-9 W; piecewise-linear would be off by up to
  C1 (0.25 kg)^2 = 0.656 W per motor at mid-interval).
paper_fit:
  c1_w_per_kg2: 10.5
  c2_w_per_kg: -46
  c3_w: 744
  gravity_mps2: 9.8
  rotors: 4
table:
  - {thrust_kgf: 0.00, thrust_n: 0.0, power_w: 186.0}
  - {thrust_kgf: 0.25, thrust_n: 2.45, power_w: 177.125}
  - {thrust_kgf: 0.50, thrust_n: 4.9, power_w: 173.5}
  - {thrust_kgf: 0.75, thrust_n: 7.35, power_w: 175.125}
  - {thrust_kgf: 1.00, thrust_n: 9.8, power_w: 182.0}
  - {thrust_kgf: 1.25, thrust_n: 12.25, power_w: 194.125}
  - {thrust_kgf: 1.50, thrust_n: 14.7, power_w: 211.5}
  - {thrust_kgf: 1.75, thrust_n: 17.15, power_w: 234.125}
  - {thrust_kgf: 2.00, thrust_n: 19.6, power_w: 262.0}
  - {thrust_kgf: 2.25, thrust_n: 22.05, power_w: 295.125}
  - {thrust_kgf: 2.50, thrust_n: 24.5, power_w: 333.5}
  - {thrust_kgf: 2.75, thrust_n: 26.95, power_w: 377.125}
  - {thrust_kgf: 3.00, thrust_n: 29.4, power_w: 426.0}
  - {thrust_kgf: 3.25, thrust_n: 31.85, power_w: 480.125}
  - {thrust_kgf: 3.50, thrust_n: 34.3, power_w: 539.5}
  - {thrust_kgf: 3.75, thrust_n: 36.75, power_w: 604.125}
  - {thrust_kgf: 4.00, thrust_n: 39.2, power_w: 674.0}
  - {thrust_kgf: 4.25, thrust_n: 41.65, power_w: 749.125}
