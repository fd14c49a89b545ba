#pragma once
// LiPo battery pack as an equivalent circuit (Thevenin model, one RC pair; Chen and
// Rincon-Mora, IEEE Trans. Energy Conversion 2006, with a generic LiPo open-circuit curve):
//   V_t = n_s (V_oc(SoC) - v_1 - i R_0),   dv_1/dt = i / C_1 - v_1 / (R_1 C_1),
//   dSoC/dt = -i / (3600 Q_Ah)
// per cell, with i the pack current (cells in series carry the same current). The load is a
// power P: i solves P = V_t i, the larger-voltage root. Equations: docs/PHYSICS.md.
// With E = n_s (V_oc - v_1) and R = n_s R_0: i = 2 P / (E + sqrt(E^2 - 4 R P)); the pack can
// deliver at most E^2 / (4 R), at i = E / (2 R), V_t = E / 2.

#include <vector>

namespace skyrelay::physics {

struct BatteryModel {
  int cells_series = 6;            ///< n_s
  double capacity_ah = 2.0;        ///< Q
  double r0_ohm_per_cell = 0.004;  ///< series resistance
  double r1_ohm_per_cell = 0.002;  ///< RC pair resistance
  double c1_f_per_cell = 2000.0;   ///< RC pair capacitance
  double cutoff_v_per_cell = 3.3;  ///< the flight ends when the loaded cell voltage reaches it
  /// Open-circuit voltage per cell versus state of charge: strictly increasing SoC in [0, 1]
  /// and the voltage there, interpolated linearly. Empty: a generic LiPo curve.
  std::vector<double> ocv_soc;
  std::vector<double> ocv_v;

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
  double v_rc_per_cell = 0.0;   ///< v_1
  double current_a = 0.0;       ///< pack current (> 0 discharging)
  double voltage_v = 0.0;       ///< terminal voltage of the pack
  double energy_drawn_j = 0.0;  ///< integral of the load power (what the loads received)
  double heat_j = 0.0;          ///< dissipated in R_0 and R_1 (exact for the current held)
  /// The terminal voltage reached n_s cutoff, or the load exceeded the largest power the pack
  /// can deliver. Latched: a pack that recovers at rest stays at cutoff (the flight has ended).
  bool at_cutoff = false;
};

/// Generic LiPo open-circuit voltage [V] per cell, the fit of Chen and Rincon-Mora (IEEE Trans.
/// Energy Conversion 21(2), 2006, fitted to an 850 mAh polymer Li-ion cell):
///   V_oc = -1.031 e^(-35 SoC) + 3.685 + 0.2156 SoC - 0.1178 SoC^2 + 0.3201 SoC^3,
/// 2.654 V empty, 3.80 V at half charge, 4.103 V full. soc is clamped to [0, 1].
double generic_lipo_ocv_per_cell_v(double soc);

/// Largest power [W] the pack can deliver in its current state: E^2 / (4 n_s R_0) (infinite for
/// R_0 = 0), with E = n_s (V_oc - v_1); 0 if E <= 0.
double battery_max_power_w(const BatteryModel& m, const BatteryState& s);

/// Initial state at a state of charge, at rest: voltage_v = n_s V_oc(soc).
BatteryState battery_initial_state(const BatteryModel& m, double soc = 1.0);

/// Terminal voltage [V] the pack would have under load power p_w in its current state (no
/// state change); the larger root. If p_w exceeds what the pack can deliver, the voltage at the
/// maximum-power point.
double battery_loaded_voltage_v(const BatteryModel& m, const BatteryState& s, double p_w);

/// One step of dt under load power p_w: solves for the current at the start of the step, holds it
/// over the step, advances SoC and the RC pair exactly for it (v_1 relaxes as
/// v_1 = i R_1 + (v_1,0 - i R_1) e^(-dt / (R_1 C_1))), adds the delivered power times dt to
/// energy_drawn_j (p_w dt unless p_w exceeds battery_max_power_w) and the R_0, R_1 heat to
/// heat_j, and sets at_cutoff. p_w < 0 charges (regenerative braking). Afterwards current_a is
/// the current held and voltage_v the terminal voltage at the end of the step for it. Non-finite
/// inputs count as 0; never produces non-finite state.
void battery_step(const BatteryModel& m, BatteryState& s, double p_w, double dt_s);

/// The step length and the RC pair's relaxation over it, 1 - e^(-dt / (R_1 C_1)) (0 without
/// R_1): the same every step of a fixed-step simulation, so a simulator computes it once.
struct BatteryStepConstants {
  double dt_s = 0.0;        ///< > 0, or 0 for a step that changes nothing
  double rc_relaxed = 0.0;  ///< 1 - e^(-dt / tau), tau = R_1 C_1
};
BatteryStepConstants battery_step_constants(const BatteryModel& m, double dt_s);
/// battery_step with its constants computed beforehand (battery_step_constants(m, dt_s)).
void battery_step(const BatteryModel& m, BatteryState& s, double p_w,
                  const BatteryStepConstants& c);

}  // namespace skyrelay::physics
