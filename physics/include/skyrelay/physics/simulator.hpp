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

/// Vehicle state after a step. World frame z up; body frame x forward, y left, z up.
struct VehicleState {
  double t_s = 0.0;
  Eigen::Vector3d p_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body_radps = Eigen::Vector3d::Zero();
  std::array<double, 4> motor_thrust_n{};  ///< rotor order as in Mixer
  std::array<double, 4> motor_power_w{};   ///< electrical, per motor
  double power_w = 0.0;                    ///< motors + payload + navigation [W]
  double energy_j = 0.0;                   ///< integral of power_w since t = 0 (trapezoidal)
  double motor_energy_j = 0.0;             ///< the motors' share of energy_j
  double state_of_charge = 1.0;            ///< 1 - energy / battery, >= 0
  bool battery_depleted = false;
  double depletion_time_s = -1.0;  ///< when energy reached the battery, -1 before that
  Eigen::Vector3d p_ref_world_m = Eigen::Vector3d::Zero();   ///< reference at t_s
  Eigen::Vector3d wind_world_mps = Eigen::Vector3d::Zero();  ///< mean + gust at t_s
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
/// When the integrated energy reaches model.battery_energy_j the step is the last one:
/// depletion_time_s is interpolated inside it (energy is quadratic over a step), step() does
/// nothing afterwards, and energy_j keeps the full last step (at most one step's energy over).
/// Turbulence draws from skyrelay::Rng seeded with derive_seed(seed, 0).
///
/// Determinism: the same model, gains, wind, reference and seed give bit-identical states.
class Simulator {
 public:
  /// Throws std::invalid_argument on a bad model or timing.
  Simulator(const VehicleModel& model, const ControllerGains& gains, const WindModel& wind,
            Reference reference, std::uint64_t seed);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  /// One physics step. No-op once the battery is depleted.
  void step();
  /// Steps until state().t_s >= t_s (within half a step) or the battery is depleted.
  void run_until(double t_s);

  const VehicleState& state() const;
  const Reference& reference() const;
  const VehicleModel& model() const;
  /// Electrical power of one motor [W] at thrust [N] and air-relative velocity [m/s, body], as
  /// the simulator computes it (motor curve, plus the inflow correction if enabled).
  double motor_power_w(double thrust_n, const Eigen::Vector3d& v_rel_body_mps) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skyrelay::physics
