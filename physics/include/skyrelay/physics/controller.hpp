#pragma once
// Geometric tracking controller on SE(3) (Lee, Leok and McClamroch, CDC 2010) with feed-forward
// of the reference acceleration and an integral on the position error.

#include <Eigen/Core>

#include "skyrelay/physics/reference.hpp"

namespace skyrelay::physics {

/// Gains per unit mass / inertia so that they do not change with payload:
/// a_cmd = -k_p e_p - k_v e_v - k_i int(e_p) + a_ref + g e3,  F = m a_cmd,
/// M = J (-k_R e_R - k_w e_w) + w x J w.
struct ControllerGains {
  double position_1ps2 = 4.0;      ///< k_p [1/s^2]: omega_n = 2 rad/s
  double velocity_1ps = 3.6;       ///< k_v [1/s]: zeta = 0.9
  double integral_1ps3 = 0.5;      ///< k_i [1/s^3]: removes steady drag/wind errors
  double integral_limit_ms = 5.0;  ///< |int(e_p) dt| per axis clamp [m s] (anti-windup)
  double attitude_1ps2 = 144.0;    ///< k_R [1/s^2]: omega_n = 12 rad/s
  double rate_1ps = 16.8;          ///< k_w [1/s]: zeta = 0.7; k_w > tau_motor k_R for stability
  double max_tilt_rad = 1.0;       ///< commanded thrust direction kept within this of vertical
  double rate_hz = 500.0;          ///< controller update rate; commands are held in between
};

/// Gains derived from the vehicle's rotor dynamics so that the loops are stable whatever the
/// rotor lag. With a first-order rotor of time constant tau under the attitude loop,
/// J th'' = M / (tau s + 1), M = J (-k_R th - k_w th'), the characteristic polynomial is
/// tau s^3 + s^2 + k_w s + k_R; Routh: stable iff k_w > tau k_R. With k_R = w^2, k_w = 2 zeta w
/// (zeta = 0.7) that is w < 2 zeta / tau; we take w = min(12 rad/s, zeta / tau), a factor of 2
/// below the limit. The position loop runs at most a quarter of the attitude bandwidth:
/// w_p = min(2 rad/s, w / 4), k_p = w_p^2, k_v = 1.8 w_p, k_i = 0.5 (w_p / 2)^3.
ControllerGains derive_gains(double rotor_time_constant_s, double rate_hz = 500.0);

/// True if the attitude loop of `g` is stable with rotor time constant tau (k_w > tau k_R).
bool attitude_loop_stable(const ControllerGains& g, double rotor_time_constant_s);

/// Output of one controller update.
struct ControlCommand {
  double collective_n = 0.0;  ///< thrust along body z [N]
  Eigen::Vector3d torque_body_nm = Eigen::Vector3d::Zero();
};

class GeometricController {
 public:
  GeometricController(const ControllerGains& gains, double mass_kg,
                      const Eigen::Vector3d& inertia_diag_kgm2, double gravity_mps2);

  /// One update from the measured state (world position/velocity, body-to-world rotation,
  /// body rates) against the reference; dt_s is the time since the previous update (for the
  /// integral). The desired body rate is taken as zero (no jerk feed-forward).
  ControlCommand update(const ReferenceSample& ref, const Eigen::Vector3d& p_world_m,
                        const Eigen::Vector3d& v_world_mps, const Eigen::Matrix3d& R_world_body,
                        const Eigen::Vector3d& omega_body_radps, double dt_s);

  const Eigen::Vector3d& position_integral_ms() const { return integral_ms_; }
  /// Largest collective thrust the rotors can give now [N] (infinite by default). When the
  /// commanded force exceeds it, its vertical component is kept (up to the limit) and the
  /// horizontal one shortened: holding altitude comes before tracking.
  void set_max_collective_n(double max_collective_n) { max_collective_n_ = max_collective_n; }

 private:
  ControllerGains gains_;
  double mass_kg_;
  Eigen::Vector3d inertia_;
  double gravity_mps2_;
  Eigen::Vector3d integral_ms_ = Eigen::Vector3d::Zero();
  double max_collective_n_ = 1e300;
  double tan_max_tilt_;  // tan(gains_.max_tilt_rad)
  // The heading axis (cos yaw, sin yaw, 0) of the last reference yaw: yaw rarely changes, and
  // the controller runs at up to 1 kHz.
  double heading_yaw_rad_ = 0.0;
  Eigen::Vector3d heading_world_ = Eigen::Vector3d::UnitX();
};

}  // namespace skyrelay::physics
