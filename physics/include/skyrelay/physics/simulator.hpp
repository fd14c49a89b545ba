#pragma once
// The closed loop: reference -> controller -> mixer -> motors -> Bullet rigid body, with
// aerodynamics, wind and the electrical energy drawn from the battery.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>

#include "skyrelay/physics/aero.hpp"
#include "skyrelay/physics/controller.hpp"
#include "skyrelay/physics/reference.hpp"
#include "skyrelay/physics/vehicle.hpp"

namespace skyrelay::physics {

/// How a flight stands or ended. battery_depleted: the pack reached its cut-off with the vehicle
/// on the ground; landed: a battery failsafe landed it before the end of its plan.
enum class FlightOutcome { flying, completed, battery_depleted, landed, crashed };
/// What ended a crashed flight. battery: the pack's cut-off stopped the motors in the air.
enum class CrashCause { none, ground_impact, unplanned_ground_contact, tilt, non_finite, battery };
const char* to_string(FlightOutcome o);
const char* to_string(CrashCause c);

/// Vehicle state after a step. World frame z up; body frame x forward, y left, z up.
struct VehicleState {
  double t_s = 0.0;
  Eigen::Vector3d p_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body_radps = Eigen::Vector3d::Zero();
  std::array<double, 4> motor_thrust_n{};     ///< rotor order as in Mixer
  std::array<double, 4> motor_power_w{};      ///< electrical, per motor
  std::array<double, 4> rotor_speed_radps{};  ///< bemt: rotor speeds (0 for table_fit)
  double shaft_power_w = 0.0;                 ///< bemt: sum of the rotors' aerodynamic shaft powers
  double battery_voltage_v = 0.0;             ///< bemt: pack terminal voltage (0 for table_fit)
  double battery_current_a = 0.0;             ///< bemt: pack current
  double power_w = 0.0;                       ///< motors + payload + navigation + external load [W]
  double payload_energy_j = 0.0;              ///< payload + navigation + external share of energy_j
  double energy_j = 0.0;                      ///< integral of power_w since t = 0 (trapezoidal)
  double motor_energy_j = 0.0;                ///< the motors' share of energy_j
  double state_of_charge = 1.0;               ///< 1 - energy / battery, >= 0
  double battery_filtered_voltage_v = 0.0;    ///< bemt: what the cut-off and a monitor see
  bool battery_depleted = false;
  double depletion_time_s = -1.0;  ///< when the pack reached its cut-off, -1 before that
  bool motors_off = false;         ///< the cut-off stopped the motors
  /// Battery failsafe: the lowest level reached and when each level was reached (-1: not).
  FailsafeLevel failsafe_level = FailsafeLevel::none;
  /// The state of charge the failsafe sees: the charge counted, state_of_charge.
  double failsafe_soc = 1.0;
  double failsafe_low_s = -1.0;
  double failsafe_critical_s = -1.0;
  double failsafe_emergency_s = -1.0;
  bool failsafe_active = false;  ///< a failsafe flies the vehicle (return or land)
  Eigen::Vector3d p_ref_world_m = Eigen::Vector3d::Zero();   ///< reference at t_s
  Eigen::Vector3d wind_world_mps = Eigen::Vector3d::Zero();  ///< mean + gust at t_s
  bool ground_contact = false;
  FlightOutcome outcome = FlightOutcome::flying;
  CrashCause crash_cause = CrashCause::none;
  double outcome_time_s = -1.0;  ///< when the outcome was decided, -1 while flying
};

/// Time base: physics steps of model.physics_step_s (default 1 kHz); the controller runs every
/// round(1 / (gains.rate_hz physics_step_s)) steps (default 500 Hz: every 2nd step), which must
/// be a whole number >= 1, and its motor commands are held until the next update.
///
/// Each physics step: (controller update if due) -> wind (mean + Dryden gust advanced by dt) ->
/// rotor lags -> the wrench of the rotors' mean thrust over the step is computed here and
/// applied as a central force plus a torque (equivalent to forces at the rotor positions:
/// r_i x T_i is summed by Mixer::wrench), plus body and rotor drag at the centre of mass ->
/// one Bullet step -> motor electrical power at the new thrusts -> trapezoidal energy.
///
/// Start: at the reference's initial point, at rest, level, motors already at hover thrust.
/// table_fit: when the integrated energy reaches model.battery_energy_j the pack is cut off:
/// depletion_time_s is interpolated inside that step (energy is quadratic over a step).
///
/// Battery cut-off (both power sources): on the ground the flight ends battery_depleted; in
/// the air the motors stop (no thrust, no power), the vehicle falls, and the flight ends
/// crashed with cause battery when it hits the ground (or tilts past the limit), unless it
/// touches down slower than landing_speed_mps (then battery_depleted).
///
/// Battery failsafe (model.failsafe): after each step the monitor's state of charge
/// (VehicleState::failsafe_soc) is compared with the levels; each level reached is recorded with
/// its time. The action (failsafe.hpp) replaces the reference with a return to home (horizontal at
/// return_speed_mps, then down) or a landing where the vehicle is (straight down at
/// descent_speed_mps), both from the commanded state (C2), one waypoint per second; set_reference()
/// is ignored from then on. Touching down at the end of it ends the flight landed. Turbulence draws
/// from skyrelay::Rng seeded with derive_seed(seed, 0).
///
/// bemt (model.power): per rotor, the air velocity at the hub (body velocity through the air plus
/// omega x r) gives the BEMT loads at the rotor's speed (RotorTable); thrust and H-force act at
/// the hub, the motor's shaft torque reacts on the frame; the ESC drives each motor towards the
/// speed that gives the commanded thrust at the current inflow; the battery carries the total
/// electrical load and its terminal voltage feeds the ESCs on the next step. The flight ends at
/// the battery's cut-off (outcome battery_depleted). Energy is power x dt per step (the load is
/// held over the step), so energy_j = motor_energy_j + payload_energy_j exactly.
///
/// Ground and crashes: with a ground plane (always), contact faster than landing_speed_mps, any
/// contact while the reference is more than 1 m above the ground, tilt beyond crash_tilt_rad or
/// a non-finite state ends the flight with outcome crashed; step() is a no-op afterwards. A
/// flight that reaches the end of its reference is completed (run_until decides that).
///
/// Determinism: the same model, gains, wind, reference and seed give bit-identical states.
/// Rotor time constant [s] of a vehicle model at hover: for bemt the small-signal rotor-speed
/// time constant of motor + ESC + rotor at the hover speed (bldc_time_constant_s), for table_fit
/// motor_time_constant_s. The controller gains are built for it (derive_gains).
double hover_rotor_time_constant_s(const VehicleModel& model);
/// Largest collective thrust [N] of the four rotors in still air: T_max (table_fit) or four times
/// max_static_thrust_n at the pack's loaded voltage at cut-off (bemt: the worst case of a flight).
double max_collective_thrust_n(const VehicleModel& model);
/// The rotor table a bemt flight of this model uses (null for table_fit): built once per rotor,
/// density and range and shared by every flight and trim of the process (immutable).
std::shared_ptr<const RotorTable> flight_rotor_table(const VehicleModel& model);

class Simulator {
 public:
  /// Throws std::invalid_argument on a bad model or timing.
  Simulator(const VehicleModel& model, const ControllerGains& gains, const WindModel& wind,
            Reference reference, std::uint64_t seed);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  /// One physics step. No-op once the flight has ended (depleted or crashed).
  void step();
  /// Electrical load outside the vehicle model [W] from the next step on (the FDR's transmit
  /// power (1 + alpha) P_u, which the radio sets step by step). >= 0.
  void set_external_power_w(double p_w);
  /// Flies `reference` from now on, its time 0 at simulator time start_s (a flight planned one
  /// slot at a time: cosim::FlightSession). The state is untouched, so a reference that starts
  /// where and how the vehicle is (at rest at its end point, for Reference::open) continues
  /// the flight smoothly.
  void set_reference(Reference reference, double start_s);
  /// Marks the flight completed (at the end of its reference) unless it has ended already. A
  /// flight under a failsafe, or falling with its motors stopped, is stepped on until it has
  /// ended (at most 600 s more): it never completes in the air.
  void complete();
  /// While a failsafe flies the vehicle: the end of its reference plus 10 s to settle; with the
  /// motors stopped in the air: 60 s past now; otherwise -infinity. A caller that steps to its
  /// own plan's end steps on until then.
  double failsafe_until_s() const;
  /// Steps until state().t_s >= t_s (within half a step) or the flight has ended.
  void run_until(double t_s);

  const VehicleState& state() const;
  /// The reference flown now; its times are from reference_start_s().
  const Reference& reference() const;
  double reference_start_s() const;
  const VehicleModel& model() const;
  /// Electrical power of one motor [W] at thrust [N] and air-relative velocity [m/s, body], as
  /// the simulator computes it (motor curve, plus the inflow correction if enabled).
  double motor_power_w(double thrust_n, const Eigen::Vector3d& v_rel_body_mps) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skyrelay::physics
