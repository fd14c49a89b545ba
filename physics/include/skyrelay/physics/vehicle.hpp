#pragma once
// The physical description of the quadrotor: mass, geometry, rotors, aerodynamics, electrics.
// SI units throughout; cosim fills this from a scenario.

#include <Eigen/Core>
#include <optional>

#include "skyrelay/physics/battery.hpp"
#include "skyrelay/physics/bldc.hpp"
#include "skyrelay/physics/failsafe.hpp"
#include "skyrelay/physics/motor.hpp"
#include "skyrelay/physics/power_source.hpp"
#include "skyrelay/physics/rotor.hpp"

namespace skyrelay::physics {

/// Where the motors' electrical power comes from.
///   bemt: first principles. Each rotor's thrust, torque and H-force come from blade-element
///         momentum theory (rotor.hpp) at its speed and air velocity; the rotor speed is the
///         state of a brushless motor driven by its ESC (bldc.hpp) from the battery bus, whose
///         voltage sags under load (battery.hpp); the flight ends at the battery's cut-off.
///   table_fit: the paper's Table I fit as a static function of thrust per motor (motor.hpp)
///         with a first-order thrust lag and energy counted against the nominal capacity: the
///         like-for-like check of the analytic model, which it matches by construction.
/// (PowerSource: power_source.hpp.)

/// The rotorcraft hardware of the bemt power source (from a vehicle file, vehicle_file.hpp).
struct RotorcraftModel {
  RotorModel rotor;      ///< one of the four identical rotors
  BldcModel motor;       ///< motor + ESC + rotor inertia
  BatteryModel battery;  ///< capacity_ah is set so that nominal energy = battery_energy_j
  /// Parasite drag area C_D A [m^2] along body x, y, z (frame plus payload), replacing the
  /// isotropic drag_coefficient * frame_area_m2 of table_fit.
  Eigen::Vector3d drag_area_body_m2 = Eigen::Vector3d::Zero();
};

struct VehicleModel {
  // Mass and geometry.
  double frame_mass_kg = 3.25;   ///< U_w: frame with its battery (MODEL_NOTES)
  double payload_mass_kg = 0.0;  ///< RIS elements or FDR antennas (R_w)
  double frame_side_m = 0.5;     ///< square frame; rotors at its corners (arm = side / sqrt 2)
  double frame_height_m = 0.15;  ///< box height, for the inertia only
  /// Principal moments [kg m^2] about body x, y, z. Unset: a uniform box frame_side x
  /// frame_side x frame_height of the total mass.
  std::optional<Eigen::Vector3d> inertia_diag_kgm2;

  // Rotors.
  double max_thrust_n = 17.0 * 9.8;         ///< T_max, all four rotors together
  double motor_time_constant_s = 0.05;      ///< first-order thrust lag of each rotor
  double yaw_moment_coefficient_m = 0.016;  ///< reaction torque per newton of thrust
  double rotor_radius_m = 0.19;             ///< 15-inch propeller; used by the inflow model only
  MotorCurve motor;                         ///< electrical power of one motor vs its thrust

  // Aerodynamics.
  double drag_coefficient = 0.005;          ///< C_d (Table I)
  double frame_area_m2 = 0.25;              ///< A_UAV (Table I), used in every direction
  double air_density_kgpm3 = 1.225;         ///< rho_a
  double rotor_drag_coefficient_spm = 0.0;  ///< linear rotor drag, see rotor_drag_body_n()
  /// Off (default): motor power is the motor curve of thrust alone, the paper's assumption.
  /// On: the curve is read as the hover characteristic and the change of ideal induced power
  /// with airspeed is added, P = max(0, P_curve(T) - (T v_h - T (V_c + v_i)) / inflow_efficiency)
  /// per rotor (see momentum_inflow()), so power per unit thrust falls with forward speed.
  bool inflow_model = false;
  /// Ideal induced power / the electrical power it costs (figure of merit times motor and ESC
  /// efficiency), used only by the inflow model.
  double inflow_efficiency = 0.5;

  // Electrical.
  double payload_power_w = 0.0;             ///< P_c,d: RIS or FDR consumption
  double navigation_power_w = 0.0;          ///< P_tr
  double battery_energy_j = 45.0 * 3600.0;  ///< B_c (45 Wh)

  // First-principles hardware (power == bemt).
  PowerSource power = PowerSource::table_fit;
  RotorcraftModel rotorcraft;

  // Ground and crashes. The ground is the plane z = ground_height_m.
  double ground_height_m = 0.0;
  double landing_speed_mps = 1.0;  ///< ground contact faster than this is a crash
  double crash_tilt_rad = 1.4;     ///< tilt beyond this (80 deg) is a crash
  FailsafeModel failsafe;          ///< battery failsafe (failsafe.hpp)

  // Environment and integration.
  double gravity_mps2 = 9.8;
  double physics_step_s = 1e-3;

  double mass_kg() const { return frame_mass_kg + payload_mass_kg; }
  double arm_length_m() const;
  double max_thrust_per_motor_n() const { return max_thrust_n / 4.0; }
  Eigen::Vector3d inertia_kgm2() const;
  /// Horizontal acceleration [m/s^2] the vehicle can hold level with `thrust_fraction` of
  /// T_max: sqrt((f T_max / m)^2 - g^2), 0 if it cannot hover with that fraction. A sensible
  /// max_accel_mps2 for Reference leaves headroom for the controller (f ~ 0.6-0.8).
  double level_accel_limit_mps2(double thrust_fraction) const;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// Body drag [N] in the world frame of a vehicle with attitude R_world_body moving through the
/// air at v_rel_world (vehicle velocity minus wind). bemt: per body axis,
/// F_b = -1/2 rho |v| (C_D A)_b v_b with v_b = R^T v_rel; table_fit: the isotropic
/// body_drag_n of C_d A_UAV (aero.hpp).
Eigen::Vector3d drag_world_n(const VehicleModel& m, const Eigen::Matrix3d& R_world_body,
                             const Eigen::Vector3d& v_rel_world_mps);

/// table_fit: electrical power [W] of one motor at thrust_n whose disc moves through the air at
/// v_rel_body (body frame): the motor curve, less the change of ideal induced power with inflow
/// when inflow_model is on (see VehicleModel::inflow_model).
double table_fit_motor_power_w(const VehicleModel& m, double thrust_n,
                               const Eigen::Vector3d& v_rel_body_mps);

}  // namespace skyrelay::physics
