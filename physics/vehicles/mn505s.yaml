# The paper's UAV-mounted RIS: T-MOTOR MN505-S KV320 motors (Tyrovolas et al., IEEE IoT-J 2024,
# Sec. II-C and Table I) on the paper's airframe, with the 20 x 6 propeller the motor is sold
# for. Every number carries its source; none is tuned to match Table I.
# The paper's A_UAV = 0.25 m^2 (a 0.5 m square) cannot carry 20 in propellers: adjacent discs
# would overlap by 8 mm. The frame here is the smallest square that leaves a tip gap of 10 % of
# the diameter. Rotor-rotor interference is not modelled.
name: mn505s
source: >
  Motor: T-MOTOR MN505-S KV320 datasheet (store.tmotor.com, "MN505-S KV320 Motor Navigator
  Type": 6S, 225 g, 55 A / 1300 W for 180 s, recommended propellers P20x6 and P22x6.6).
  Airframe: the paper's Table I. Propeller: measured planform of the APC 19x12E (UIUC Propeller
  Database, Brandt et al.) scaled to 20 in, pitch rescaled to 6 in.
frame:
  mass_kg: 3.25                 # U_w, frame with battery (paper, Table I)
  # Rotors at the corners, side 1.1 D = 0.56 m (wheelbase 0.79 m): skyrelay estimate, the
  # smallest frame on which the datasheet's P20x6 clears its neighbour by 10 % of its diameter
  # (docs/vehicle_sources.md, section 1); the paper's A_UAV stays the drag reference of table_fit.
  side_m: 0.56
  height_m: 0.15                # skyrelay estimate (inertia only)
  # Parasite drag area C_D A of a ~0.5 m quadrotor frame with arms, motors, battery and landing
  # gear: estimate 0.06 m^2 (range 0.04-0.08) broadside; 0.10 m^2 seen from below (arms, props
  # and plates), estimate. The payload is added by skyrelay (RIS panel: flat plate, body z).
  drag_area_m2: [0.06, 0.06, 0.10]
rotor:
  radius_m: 0.254               # 20 in diameter (datasheet's P20x6)
  blades: 2
  hub_radius_over_R: 0.15
  # APC 19x12E as measured (UIUC database geometry, c/R scales with the radius), each station's
  # pitch angle rescaled to a 6 in pitch, tan(beta) x 6/12: the P20x6's own geometry is not
  # published.
  geometry:   # [r/R, c/R, beta_deg]
    - [0.15, 0.112, 18.71]   # beta 34.11 deg as measured
    - [0.20, 0.126, 24.91]   # beta 42.88 deg as measured
    - [0.25, 0.141, 23.37]   # beta 40.83 deg as measured
    - [0.30, 0.152, 19.33]   # beta 35.05 deg as measured
    - [0.35, 0.158, 16.37]   # beta 30.43 deg as measured
    - [0.40, 0.160, 14.19]   # beta 26.83 deg as measured
    - [0.45, 0.159, 12.53]   # beta 23.97 deg as measured
    - [0.50, 0.154, 11.22]   # beta 21.64 deg as measured
    - [0.55, 0.147, 10.17]   # beta 19.73 deg as measured
    - [0.60, 0.138, 9.19]   # beta 17.93 deg as measured
    - [0.65, 0.127, 8.30]   # beta 16.26 deg as measured
    - [0.70, 0.114, 7.60]   # beta 14.95 deg as measured
    - [0.75, 0.102, 7.01]   # beta 13.81 deg as measured
    - [0.80, 0.089, 6.57]   # beta 12.98 deg as measured
    - [0.85, 0.077, 6.16]   # beta 12.19 deg as measured
    - [0.90, 0.065, 5.97]   # beta 11.81 deg as measured
    - [0.95, 0.049, 5.68]   # beta 11.25 deg as measured
    - [1.00, 0.032, 5.38]   # beta 10.66 deg as measured
motor:
  kv_rpm_per_v: 320             # datasheet
  winding_resistance_ohm: 0.075 # estimate: not published; 0.06-0.09 ohm for this stator class
  no_load_current_a: 1.0        # estimate: not published; ~1 A at 10 V for this stator class
  max_current_a: 55             # datasheet, 180 s peak
  esc_efficiency: 0.95          # estimate (0.93-0.97 for multirotor ESCs)
  rotor_inertia_kgm2: 6.0e-4    # estimate: 20 in carbon propeller m R^2 / 3 plus the motor bell
battery:                        # LiPo; capacity follows uav.battery_wh (nominal energy)
  cells_series: 6              # datasheet: 6S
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
