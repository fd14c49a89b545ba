# The rotorcraft of Zeng, Xu and Zhang, "Energy Minimization for Wireless Communication With
# Rotary-Wing UAV", IEEE Trans. Wireless Commun. 18(4), 2019, Table I, as a quadrotor.
# Zeng's Table I describes one equivalent rotor (R = 0.4 m, A = 0.503 m^2); here the same total
# disc area is split over four rotors of R = 0.2 m (4 pi 0.2^2 = 0.503 m^2) at the same solidity
# and tip speed, so the momentum-theory and profile terms of Zeng's model are unchanged.
# Zeng gives no motor, battery or airframe: those entries are estimates, marked as such.
name: zeng2019
source: >
  Zeng, Xu, Zhang, IEEE TWC 2019, Table I (W = 20 N, A = 0.503 m^2, s = 0.05, U_tip = 120 m/s,
  delta = 0.012, k = 0.1, d0 = 0.6, rho = 1.225); motor and battery are skyrelay estimates.
frame:
  mass_kg: 2.0408               # W = 20 N at g = 9.8 (Zeng, Table I)
  side_m: 0.5                   # estimate: rotors of R = 0.2 m at the corners of a 0.5 m frame
  height_m: 0.15                # estimate (inertia only)
  # Fuselage drag: d0 s A = 0.6 x 0.05 x 0.503 = 0.0151 m^2 (Zeng's S_FP; equivalent flat-plate
  # area, the same in every direction)
  drag_area_m2: [0.0151, 0.0151, 0.0151]
rotor:
  radius_m: 0.2                 # 4 rotors with Zeng's total disc area 0.503 m^2
  blades: 2                     # estimate
  hub_radius_over_R: 0.15       # estimate
  # Chord: solidity s = B c / (pi R) = 0.05 -> c/R = 0.0785 (Zeng, Table I). Pitch: linear twist
  # of -10 deg per radius (estimate), collective 1.7 deg at 0.75 R, chosen so that the rotor
  # hovers the 20 N vehicle at Zeng's tip speed of 120 m/s (omega = 600 rad/s).
  geometry:   # [r/R, c/R, beta_deg]
    - [0.15, 0.0785, 7.70]
    - [0.20, 0.0785, 7.20]
    - [0.25, 0.0785, 6.70]
    - [0.30, 0.0785, 6.20]
    - [0.35, 0.0785, 5.70]
    - [0.40, 0.0785, 5.20]
    - [0.45, 0.0785, 4.70]
    - [0.50, 0.0785, 4.20]
    - [0.55, 0.0785, 3.70]
    - [0.60, 0.0785, 3.20]
    - [0.65, 0.0785, 2.70]
    - [0.70, 0.0785, 2.20]
    - [0.75, 0.0785, 1.70]
    - [0.80, 0.0785, 1.20]
    - [0.85, 0.0785, 0.70]
    - [0.90, 0.0785, 0.20]
    - [0.95, 0.0785, -0.30]
    - [1.00, 0.0785, -0.80]
  airfoil:
    cd0: 0.012                  # delta, Zeng's profile drag coefficient (Table I)
    reynolds_exponent: 0.0      # Zeng's delta is one constant
    cd_lift_factor: 0.0         # Zeng's profile power has no lift-dependent drag
motor:                          # estimate: a 4S multirotor motor sized to hover at ~60 % duty
  kv_rpm_per_v: 650
  winding_resistance_ohm: 0.10
  no_load_current_a: 0.6
  max_current_a: 30
  esc_efficiency: 0.95
  rotor_inertia_kgm2: 3.0e-4    # ~20 g blade pair, m R^2 / 3, plus the motor bell
battery:                        # LiPo; capacity follows uav.battery_wh (nominal energy)
  cells_series: 4              # estimate: generic 4S LiPo
  # Reference cell: a 5 Ah high-rate (45-50C class) RC LiPo cell. New high-capacity, high-C
  # cells measure 1-4 mohm DC internal resistance (docs/vehicle_sources.md, section 4): 2.5 mohm,
  # the middle of that range (estimate, range 1-4), split 0.6 : 0.4 between R_0 and the RC pair
  # as in Chen and Rincon-Mora's fit (0.075 : 0.047 ohm), time constant R_1 C_1 = 10 s.
  # Larger packs add cells in parallel, and the resistance falls as 1 / capacity (BatteryModel).
  cell_capacity_ah: 5.0
  r0_ohm_per_cell: 0.0015
  r1_ohm_per_cell: 0.0010
  c1_f_per_cell: 10000
  cutoff_v_per_cell: 3.3        # usual LiPo cut-off under load, on the filtered voltage
zeng:                           # as stated by Zeng et al., Table I
  weight_n: 20
  disc_area_m2: 0.503
  solidity: 0.05
  tip_speed_mps: 120
  profile_drag_coefficient: 0.012
  induced_correction_k: 0.1
  fuselage_drag_ratio: 0.6
