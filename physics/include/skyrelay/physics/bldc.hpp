#pragma once
// Brushless DC motor with its electronic speed controller (ESC): the electrical and mechanical
// side of one rotor. The rotor speed is a state, driven by the motor torque against the rotor's
// aerodynamic torque and inertia, so thrust lag emerges from the hardware instead of being a
// free constant. Equations: docs/PHYSICS.md.
//
//   motor constant  K = 1 / (Kv [rad/s/V])  [V s/rad = N m/A]
//   ESC             u_m = d V_bus (duty d in [0, 1])
//   winding current i = (u_m - K omega) / R_w, clamped to [-i_max, i_max]
//   shaft torque    Q_m = K (i - i_0 sign(omega))   (i_0: no-load current, friction and iron)
//   rotor           J d omega / dt = Q_m - Q_aero
//   bus current     i_bus = d i / eta_esc   (i > 0);  d i eta_esc (i < 0, braking)
//   electrical power at the bus: P = V_bus i_bus
// Under the current limit the ESC lowers the duty to d = (K omega + R_w i) / V_bus, so P is the
// terminal power (K omega + R_w i) i over (times) eta.
//
// With the duty's clamps and the current limit the right-hand side is piecewise linear and
// non-increasing in omega, so bldc_step integrates it exactly (exponential on each linear piece,
// crossing the kinks in turn): stable and accurate for any dt.

namespace skyrelay::physics {

/// Motor + ESC + rotor inertia. Immutable.
struct BldcModel {
  double kv_rpm_per_v = 320.0;          ///< Kv [rpm/V]
  double winding_resistance_ohm = 0.1;  ///< R_w (phase-to-phase)
  double no_load_current_a = 0.5;       ///< i_0
  double max_current_a = 40.0;          ///< ESC / motor current limit
  double esc_efficiency = 0.95;         ///< eta_esc
  double rotor_inertia_kgm2 = 2e-4;     ///< J: motor bell + propeller about the shaft
  /// Speed governor of the ESC: duty = feed-forward for the commanded speed + this gain times
  /// the speed error, in volts per rad/s (0: open-loop throttle).
  double governor_gain_v_per_radps = 0.05;

  double torque_constant_nm_per_a() const;  ///< K
  /// Throws std::invalid_argument naming the problem.
  void validate() const;
};

/// What a step needs of a BldcModel that is the same every step: the torque constant, the
/// reciprocals of the model's parameters and the kinks fixed by the model alone. A simulator
/// computes it once per motor model, so that a step multiplies where it would divide (four
/// motors step at 1 kHz). Immutable.
struct BldcConstants {
  explicit BldcConstants(const BldcModel& m);
  BldcModel model;
  double k = 0.0;                  ///< torque constant K [N m/A]
  double inv_k = 0.0;              ///< 1 / K
  double inv_r = 0.0;              ///< 1 / R_w
  double inv_eta = 1.0;            ///< 1 / eta_esc
  double inv_j = 0.0;              ///< 1 / J
  double inv_g = 0.0;              ///< 1 / g (0 without a governor)
  double inv_g_plus_k = 0.0;       ///< 1 / (g + K)
  double omega_limit_radps = 0.0;  ///< R_w i_max / K: where the current limit starts at u = 0
};

/// Mutable state of one motor.
struct BldcState {
  double omega_radps = 0.0;
  double current_a = 0.0;      ///< winding current
  double bus_current_a = 0.0;  ///< drawn from the battery bus
  double duty = 0.0;
  double shaft_torque_nm = 0.0;
  double electrical_power_w = 0.0;  ///< V_bus i_bus at the end of the step
  /// V_bus i_bus averaged over the last step (integrated exactly with the speed): feed this to
  /// the battery so that the energy balance closes for any dt.
  double mean_electrical_power_w = 0.0;
};

/// Torques seen by the rotor over one step. The ESC's feed-forward uses q_feedforward_nm; the
/// rotor is loaded by q_load_nm + dq_load_domega_nm_s (omega - omega_start), which is integrated
/// with the speed (implicit in the aerodynamic slope too). An ESC that only estimates the load
/// passes its estimate as q_feedforward_nm and the true torque as q_load_nm.
struct BldcLoad {
  double q_feedforward_nm = 0.0;     ///< aerodynamic torque estimate at the commanded speed
  double q_load_nm = 0.0;            ///< aerodynamic torque at the start of the step
  double dq_load_domega_nm_s = 0.0;  ///< its slope dQ/domega (>= 0), held over the step
};

/// Steady-state duty and winding current that hold speed omega against aerodynamic torque
/// q_aero at bus voltage v_bus (the ESC's feed-forward). Duty is clamped to [0, 1].
double bldc_feedforward_duty(const BldcModel& m, double omega_radps, double q_aero_nm,
                             double v_bus_v);

/// One step of dt: ESC duty from the commanded speed (feed-forward with the aerodynamic torque
/// estimate q_aero_nm plus governor), winding current, torque, and the rotor speed integrated
/// exactly over the step with q_aero_nm as the load held constant (the back-EMF and governor
/// terms are inside the exact solution, so it is stable for any dt). Non-finite inputs are
/// treated as 0; never produces non-finite state. Same as bldc_step_with_load with
/// {q_aero_nm, q_aero_nm, 0}.
void bldc_step(const BldcModel& m, BldcState& s, double omega_command_radps, double q_aero_nm,
               double v_bus_v, double dt_s);

/// One step of dt with separate feed-forward and load torques (see BldcLoad).
void bldc_step_with_load(const BldcModel& m, BldcState& s, double omega_command_radps,
                         const BldcLoad& load, double v_bus_v, double dt_s);
/// The same step with the model's constants computed beforehand (BldcConstants(m)): the same
/// equations, for a caller that steps one model many times.
void bldc_step_with_load(const BldcConstants& c, BldcState& s, double omega_command_radps,
                         const BldcLoad& load, double v_bus_v, double dt_s);

/// Small-signal time constant [s] of the rotor speed about a steady operating point with the
/// duty and current inside their limits. Linearising J d omega/dt = Q_m - Q_aero with
/// u_m = u_ff + g (omega_cmd - omega) gives d Q_m / d omega = -K (K + g) / R_w, so
///   tau = J / (K^2 / R_w + K g / R_w + dQ/domega),
/// dQ/domega being the slope of the aerodynamic torque that the feed-forward does not follow
/// (2 Q / omega for Q ~ omega^2 with a feed-forward held at the commanded speed; 0 if the
/// feed-forward is recomputed from the current speed's torque, which cancels the slope).
double bldc_time_constant_s(const BldcModel& m, double dq_domega_nm_s);

}  // namespace skyrelay::physics
