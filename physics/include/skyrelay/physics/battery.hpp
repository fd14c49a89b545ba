#pragma once
// LiPo battery pack as an equivalent circuit (Thevenin model, one RC pair; Chen and
// Rincon-Mora, IEEE Trans. Energy Conversion 2006), built from one reference cell:
//   V_t = n_s (V_oc(SoC) - v_1 - i R_0),   dv_1/dt = i / C_1 - v_1 / (R_1 C_1),
//   dSoC/dt = -i / (3600 Q)
// per series group, with i the pack current (the groups in series carry the same current) and
// Q the pack's capacity. A group is cells_parallel() cells of the reference cell's family in
// parallel: within a family of the same C-rating the resistance-capacity product and the time
// constants are fixed, so a group of capacity Q has R_0 = R_0,cell Q_cell / Q,
// R_1 = R_1,cell Q_cell / Q and C_1 = C_1,cell Q / Q_cell (n_p cells in parallel divide the
// resistance by n_p and multiply the capacitance by n_p; a fractional remainder is a larger or
// smaller cell of the same family). The load is a power P: i solves P = V_t i, the
// larger-voltage root. With E = n_s (V_oc - v_1) and R = n_s R_0: i = 2 P / (E + sqrt(E^2 - 4 R
// P)); the pack can deliver at most E^2 / (4 R), at i = E / (2 R), V_t = E / 2. The cut-off acts on
// the terminal voltage low-passed with time constant cutoff_filter_s, as a flight controller's
// battery monitor does (PX4 filters the measured voltage with a 1 s time constant; ArduPilot waits
// for BATT_LOW_TIMER = 10 s below its threshold): a gust's current spike does not end a flight, a
// pack that cannot hold the load does within a few tenths of a second. Equations and sources:
// docs/PHYSICS.md.

#include <vector>

namespace skyrelay::physics {

struct BatteryModel {
  int cells_series = 6;      ///< n_s
  double capacity_ah = 5.0;  ///< Q, the pack's (each series group's) capacity
  /// The reference cell: its capacity and equivalent-circuit values (one cell, not a group).
  double cell_capacity_ah = 5.0;   ///< Q_cell
  double r0_ohm_per_cell = 0.004;  ///< R_0,cell, series resistance of the reference cell
  double r1_ohm_per_cell = 0.002;  ///< R_1,cell, RC pair resistance of the reference cell
  double c1_f_per_cell = 2000.0;   ///< C_1,cell, RC pair capacitance of the reference cell
  double cutoff_v_per_cell =
      3.3;                       ///< the pack is cut off when the filtered cell voltage reaches it
  double cutoff_filter_s = 1.0;  ///< time constant of the voltage the cut-off sees [s]
  /// Open-circuit voltage per cell versus state of charge: strictly increasing SoC in [0, 1]
  /// and the voltage there, interpolated linearly. Empty: the generic LiPo curve.
  std::vector<double> ocv_soc;
  std::vector<double> ocv_v;

  /// Cells in parallel per series group: round(Q / Q_cell), at least 1.
  int cells_parallel() const;
  /// Series group values for the pack's capacity: R_0,cell Q_cell / Q, R_1,cell Q_cell / Q [ohm]
  /// and C_1,cell Q / Q_cell [F].
  double r0_group_ohm() const { return r0_ohm_per_cell * cell_capacity_ah / capacity_ah; }
  double r1_group_ohm() const { return r1_ohm_per_cell * cell_capacity_ah / capacity_ah; }
  double c1_group_f() const { return c1_f_per_cell * capacity_ah / cell_capacity_ah; }
  /// Resistance of the whole pack at DC [ohm]: n_s (R_0 + R_1) of the groups.
  double pack_resistance_ohm() const { return cells_series * (r0_group_ohm() + r1_group_ohm()); }

  /// V_oc [V] per cell at soc (clamped to [0, 1]): the table, or generic_lipo_ocv_per_cell_v.
  double ocv_per_cell_v(double soc) const;
  /// Nominal energy [J] from full to empty at zero current: n_s Q 3600 int_0^1 V_oc dSoC
  /// (exact for the table's linear interpolation and for the generic curve).
  double nominal_energy_j() const;
  /// Capacity [Ah] at which nominal_energy_j() equals energy_j (the rest of the model as is).
  double capacity_for_nominal_energy_ah(double energy_j) const;
  /// Throws std::invalid_argument naming the problem.
  void validate() const;
};

struct BatteryState {
  double soc = 1.0;             ///< state of charge in [0, 1]
  double v_rc_per_cell = 0.0;   ///< v_1 of a series group
  double current_a = 0.0;       ///< pack current (> 0 discharging)
  double voltage_v = 0.0;       ///< terminal voltage of the pack
  double energy_drawn_j = 0.0;  ///< integral of the load power (what the loads received)
  double heat_j = 0.0;          ///< dissipated in R_0 and R_1 (exact for the current held)
  /// Terminal voltage low-passed with cutoff_filter_s: what a battery monitor reads [V].
  double filtered_voltage_v = 0.0;
  /// The filtered voltage reached n_s cutoff_v_per_cell, or the charge ran out. Latched: the
  /// ESCs have cut the motors, a pack that recovers at rest stays cut off.
  bool at_cutoff = false;
};

/// Generic LiPo (LiCoO2-graphite polymer) open-circuit voltage [V] per cell: the resting
/// voltage against state of charge in steps of 5 %, interpolated linearly; 4.20 V full (the
/// charge voltage), 3.84 V at half charge, 3.27 V empty. soc is clamped to [0, 1]. Source and
/// caveats: docs/PHYSICS.md, "Battery".
double generic_lipo_ocv_per_cell_v(double soc);

/// Largest power [W] the pack can deliver in its current state: E^2 / (4 n_s R_0) (infinite for
/// R_0 = 0), with E = n_s (V_oc - v_1); 0 if E <= 0.
double battery_max_power_w(const BatteryModel& m, const BatteryState& s);

/// Initial state at a state of charge, at rest: voltage_v = filtered_voltage_v = n_s V_oc(soc).
BatteryState battery_initial_state(const BatteryModel& m, double soc = 1.0);

/// Terminal voltage [V] the pack would have under load power p_w in its current state (no
/// state change); the larger root. If p_w exceeds what the pack can deliver, the voltage at the
/// maximum-power point.
double battery_loaded_voltage_v(const BatteryModel& m, const BatteryState& s, double p_w);

/// One step of dt under load power p_w: solves for the current at the start of the step, holds it
/// over the step, advances SoC and the RC pair exactly for it (v_1 relaxes as
/// v_1 = i R_1 + (v_1,0 - i R_1) e^(-dt / (R_1 C_1))), adds the delivered power times dt to
/// energy_drawn_j (p_w dt unless p_w exceeds battery_max_power_w) and the R_0, R_1 heat to
/// heat_j, low-passes the terminal voltage at the end of the step into filtered_voltage_v
/// (exactly for a voltage held over the step: v_f += (1 - e^(-dt / cutoff_filter_s)) (V_t - v_f))
/// and sets at_cutoff from it. A load beyond battery_max_power_w is met at the maximum-power
/// point (V_t = E / 2, far below any cut-off, so the filtered voltage reaches it within about
/// cutoff_filter_s). p_w < 0 charges (regenerative braking). Afterwards current_a is
/// the current held and voltage_v the terminal voltage at the end of the step for it. Non-finite
/// inputs count as 0; never produces non-finite state.
void battery_step(const BatteryModel& m, BatteryState& s, double p_w, double dt_s);

/// The step length and the RC pair's relaxation over it, 1 - e^(-dt / (R_1 C_1)) (0 without
/// R_1): the same every step of a fixed-step simulation, so a simulator computes it once.
struct BatteryStepConstants {
  double dt_s = 0.0;            ///< > 0, or 0 for a step that changes nothing
  double rc_relaxed = 0.0;      ///< 1 - e^(-dt / tau), tau = R_1 C_1
  double filter_relaxed = 1.0;  ///< 1 - e^(-dt / cutoff_filter_s) (1 without a filter)
};
BatteryStepConstants battery_step_constants(const BatteryModel& m, double dt_s);
/// battery_step with its constants computed beforehand (battery_step_constants(m, dt_s)).
void battery_step(const BatteryModel& m, BatteryState& s, double p_w,
                  const BatteryStepConstants& c);

/// Energy [J] a full pack delivers at a constant load power load_w [W] until its cut-off (the
/// filtered one above), in steps of dt_s; 0 if the load exceeds what a full pack can deliver
/// (battery_max_power_w at full charge) or is not > 0.
double battery_usable_energy_j(const BatteryModel& m, double load_w, double dt_s = 1.0);

}  // namespace skyrelay::physics
