# The paper's UAV-mounted FDR: T-MOTOR AT4130 KV230 motors (Tyrovolas et al., IEEE IoT-J 2024,
# Sec. II-C and Table I) on the paper's airframe, with a 17 x 10 propeller of the kind the motor is
# sold and tested with. Every number carries its source; none is tuned to match Table I.
name: at4130
source: >
  Motor: T-MOTOR AT4130 Long Shaft KV230 datasheet (store.tmotor.com, "AT4130 Long Shaft
  Fixed Wing Motor": 12S, 0.06 ohm, idle 1.4 A at 10 V, 60 A / 2500 W for 180 s, tested with
  APC 16x8 and 17x10 at 44.4 V). Airframe: the paper's Table I. Propeller: measured planform of
  the APC 17x12E (UIUC Propeller Database, Brandt et al.), pitch rescaled to 10 in.
frame:
  mass_kg: 3.25                 # U_w, frame with battery (paper, Table I)
  side_m: 0.5                   # A_UAV = 0.25 m^2 (paper, Table I), rotors at the corners
  height_m: 0.15                # skyrelay estimate (inertia only)
  # Parasite drag area C_D A of a ~0.5 m quadrotor frame with arms, motors, battery and landing
  # gear: estimate 0.06 m^2 (range 0.04-0.08) broadside; 0.10 m^2 seen from below (arms, props
  # and plates), estimate. The payload is added by skyrelay (RIS panel: flat plate, body z).
  drag_area_m2: [0.06, 0.06, 0.10]
rotor:
  radius_m: 0.2159              # 17 in diameter
  blades: 2
  hub_radius_over_R: 0.15
  # APC 17x12E as measured (UIUC database geometry), each station's pitch angle rescaled to a
  # 10 in pitch, tan(beta) x 10/12: the 17x10 of the datasheet's test table, whose own geometry
  # is not published.
  geometry:   # [r/R, c/R, beta_deg]
    - [0.15, 0.110, 27.17]   # beta 31.63 deg as measured
    - [0.20, 0.123, 34.97]   # beta 40.01 deg as measured
    - [0.25, 0.138, 37.63]   # beta 42.77 deg as measured
    - [0.30, 0.149, 34.85]   # beta 39.88 deg as measured
    - [0.35, 0.156, 30.50]   # beta 35.26 deg as measured
    - [0.40, 0.159, 26.82]   # beta 31.25 deg as measured
    - [0.45, 0.158, 23.87]   # beta 27.97 deg as measured
    - [0.50, 0.154, 21.52]   # beta 25.32 deg as measured
    - [0.55, 0.148, 19.58]   # beta 23.11 deg as measured
    - [0.60, 0.139, 17.92]   # beta 21.21 deg as measured
    - [0.65, 0.129, 16.51]   # beta 19.58 deg as measured
    - [0.70, 0.117, 15.43]   # beta 18.33 deg as measured
    - [0.75, 0.104, 14.59]   # beta 17.35 deg as measured
    - [0.80, 0.092, 13.93]   # beta 16.57 deg as measured
    - [0.85, 0.080, 13.32]   # beta 15.86 deg as measured
    - [0.90, 0.068, 12.89]   # beta 15.36 deg as measured
    - [0.95, 0.053, 12.43]   # beta 14.81 deg as measured
    - [1.00, 0.038, 11.95]   # beta 14.25 deg as measured
motor:
  kv_rpm_per_v: 230             # datasheet
  winding_resistance_ohm: 0.06  # datasheet (internal resistance)
  no_load_current_a: 1.4        # datasheet, idle current at 10 V
  max_current_a: 60             # datasheet, 180 s peak
  esc_efficiency: 0.95          # estimate (0.93-0.97 for multirotor ESCs)
  rotor_inertia_kgm2: 5.0e-4    # estimate: propeller m R^2 / 3 to m R^2 / 5 plus the motor bell
battery:                        # LiPo; capacity follows uav.battery_wh (nominal energy)
  cells_series: 12              # datasheet: 12S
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
