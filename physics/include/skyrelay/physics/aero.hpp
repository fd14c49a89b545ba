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
/// Each component is a first-order Gauss-Markov process of its sigma and correlation time L / V
/// (V = airspeed, Taylor's frozen-turbulence hypothesis), discretised exactly:
///   x_{k+1} = a x_k + sigma sqrt(1 - a^2) n_k,  a = exp(-V dt / L),  n_k ~ N(0, 1).
/// That is the Dryden spectrum for u; for v and w it keeps sigma and L but replaces the
/// second-order Dryden filter by a first-order one (an approximation, documented here).
/// The altitude is clamped to [10, 1000] ft. Gaussian numbers come from skyrelay::Rng with
/// Box-Muller, so the gusts are bit-identical for a given seed and call sequence. The state
/// starts from the stationary distribution.
class DrydenTurbulence {
 public:
  DrydenTurbulence(const WindModel& wind, std::uint64_t seed);

  /// Advances by dt at the given altitude [m] and airspeed [m/s]; returns the gust [m/s], world.
  const Eigen::Vector3d& step(double dt_s, double altitude_m, double airspeed_mps);
  const Eigen::Vector3d& gust_world_mps() const { return gust_world_mps_; }

  /// Standard deviations (u, v, w) [m/s] and length scales (u, v, w) [m] at an altitude [m].
  static Eigen::Vector3d sigma_mps(double w20_mps, double altitude_m);
  static Eigen::Vector3d length_scale_m(double altitude_m);

 private:
  double gaussian();

  Rng rng_;
  double w20_mps_;
  Eigen::Vector3d u_axis_, v_axis_;      // horizontal gust axes in the world frame
  Eigen::Vector3d normalized_{0, 0, 0};  // gust components in units of sigma
  Eigen::Vector3d gust_world_mps_{0, 0, 0};
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace skyrelay::physics
