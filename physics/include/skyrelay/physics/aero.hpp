#pragma once
// Aerodynamics and wind: body drag, linear rotor drag, momentum-theory inflow, mean wind and
// Dryden turbulence. World frame: x, y horizontal, z up.

#include <Eigen/Core>
#include <cstdint>

#include "skyrelay/common/rng.hpp"

namespace skyrelay::physics {

/// Body drag [N]: F = -1/2 rho C_d A |v_rel| v_rel, with v_rel = v - wind the velocity of the
/// vehicle through the air (any frame; the result is in the same frame). The same area is used in
/// every direction (the paper's A_UAV, Table I), and the force acts at the centre of mass.
Eigen::Vector3d body_drag_n(const Eigen::Vector3d& v_rel_mps, double air_density_kgpm3,
                            double drag_coefficient, double area_m2);

/// Linear rotor (blade-flapping / induced) drag [N], body frame: F = -k (sum T) P v_rel_body with
/// P the projection onto the rotor plane (body x-y) and k [s/m] the rotor drag coefficient.
Eigen::Vector3d rotor_drag_body_n(const Eigen::Vector3d& v_rel_body_mps, double total_thrust_n,
                                  double rotor_drag_coefficient_spm);

/// Ideal (momentum-theory) inflow of one rotor disc.
///   hover induced velocity  v_h = sqrt(T / (2 rho A_disc))
///   forward flight (Glauert) v_i = v_h^2 / sqrt(V_x^2 + (V_c + v_i)^2)
/// with V_x the airspeed component in the disc plane and V_c the component along the thrust axis
/// (climb, > 0 when the vehicle moves along +b3 through the air). Ideal power P = T (V_c + v_i);
/// in hover P_h = T v_h. Solved by safeguarded Newton iteration on
/// f(v) = v^2 (V_x^2 + (V_c + v)^2) - v_h^4 for its largest root in [0, v_h + max(0, -V_c)]
/// (f is increasing and convex there, so the iteration converges from the right end). In
/// descent faster than about v_h (vortex ring state) momentum theory does not hold and the result
/// is only indicative; the flights simulated here are level or gently climbing.
struct MomentumInflow {
  double hover_induced_mps = 0.0;    ///< v_h
  double induced_mps = 0.0;          ///< v_i
  double ideal_power_w = 0.0;        ///< T (V_c + v_i)
  double ideal_hover_power_w = 0.0;  ///< T v_h
};
MomentumInflow momentum_inflow(double thrust_n, double disc_area_m2, double air_density_kgpm3,
                               double axial_speed_mps, double edgewise_speed_mps);

/// Mean wind plus optional turbulence.
struct WindModel {
  double mean_speed_mps = 0.0;  ///< horizontal mean wind speed (the paper's v_a is 2.5 m/s)
  /// Direction the air moves *toward*, counter-clockwise from world +x (pi/2 = toward +y).
  double direction_rad = 0.0;
  bool turbulence = false;  ///< Dryden gusts on top of the mean wind
  /// MIL-F-8785C wind speed at 20 ft (6.1 m), setting the gust intensity sigma_w = 0.1 W20.
  /// 15 kt = 7.7 m/s is the standard's "light" turbulence.
  double turbulence_w20_mps = 7.7;

  Eigen::Vector3d mean_world_mps() const;
};

/// Dryden gusts, MIL-F-8785C low-altitude form (h < 1000 ft), with h in feet:
///   sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4,
///   L_w = h,            L_u = L_v = h / (0.177 + 0.000823 h)^1.2.
/// u is along the mean wind (world +x if there is none), v horizontal and lateral, w vertical.
/// The frozen field is advected past the vehicle at V (Taylor's hypothesis), and the one-sided
/// spectra in circular frequency omega (MIL-F-8785C, MIL-HDBK-1797) are
///   Phi_u(omega) = sigma_u^2 (2 L_u / (pi V)) / (1 + (L_u omega / V)^2),
///   Phi_v(omega) = sigma_v^2 (L_v / (pi V)) (1 + 3 (L_v omega / V)^2) / (1 + (L_v omega / V)^2)^2,
/// Phi_w likewise with sigma_w, L_w; each integrates to sigma^2 over [0, inf). u is the
/// first-order filter sigma_u sqrt(2 L_u / (pi V)) / (1 + tau s), v and w the second-order
/// sigma sqrt(L / (pi V)) (1 + sqrt(3) tau s) / (1 + tau s)^2, tau = L / V, each discretised
/// exactly for a step of dt (the transition matrix and the covariance of the noise it adds,
/// in states normalised to unit stationary variance, so that a change of V keeps the
/// intensities). V is the air speed past the vehicle, |v - v_mean wind|, with a floor for hover
/// in still air: V = sqrt(|v - v_wind|^2 + sigma_u^2 + sigma_v^2 + sigma_w^2), the random
/// sweeping of the small eddies by the energy-containing ones (Tennekes, J. Fluid Mech. 67,
/// 1975), so still-air turbulence moves a hovering vehicle at the spec's intensities.
/// The altitude is clamped to [10, 1000] ft. Gaussian numbers come from skyrelay::Rng with
/// Box-Muller, five per step whatever the speed, so the gusts are bit-identical for a given seed
/// and call sequence. The state starts from the stationary distribution.
class DrydenTurbulence {
 public:
  DrydenTurbulence(const WindModel& wind, std::uint64_t seed);

  /// Advances by dt at the given altitude [m] and speed through the mean wind |v - v_wind| [m/s]
  /// (the sweeping floor is added here); returns the gust [m/s], world.
  const Eigen::Vector3d& step(double dt_s, double altitude_m, double airspeed_mps);
  /// The advection speed the filters use: sqrt(airspeed^2 + |sigma|^2) [m/s].
  static double advection_speed_mps(double w20_mps, double altitude_m, double airspeed_mps);
  /// The Dryden one-sided PSDs [m^2/s^2 per rad/s] at circular frequency omega [rad/s] of
  /// component 0 (u), 1 (v) or 2 (w), for sigma, L and advection speed V.
  static double psd(int component, double omega_radps, double sigma_mps, double length_m,
                    double speed_mps);
  const Eigen::Vector3d& gust_world_mps() const { return gust_world_mps_; }

  /// Standard deviations (u, v, w) [m/s] and length scales (u, v, w) [m] at an altitude [m].
  static Eigen::Vector3d sigma_mps(double w20_mps, double altitude_m);
  static Eigen::Vector3d length_scale_m(double altitude_m);

 private:
  double gaussian();

  Rng rng_;
  double w20_mps_;
  Eigen::Vector3d u_axis_, v_axis_;  // horizontal gust axes in the world frame
  double u_state_ = 0.0;             // u filter, unit stationary variance
  Eigen::Vector2d v_state_{0, 0};    // v filter states, each unit stationary variance
  Eigen::Vector2d w_state_{0, 0};    // w filter states
  Eigen::Vector3d gust_world_mps_{0, 0, 0};
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace skyrelay::physics
