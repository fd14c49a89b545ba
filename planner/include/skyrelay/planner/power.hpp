#pragma once
// UAV power consumption model of the paper, Sec. II-C, eqs. (14)-(20) and eq. (1), and
// Zeng, Xu and Zhang's rotary-wing propulsion power ("Energy Minimization for Wireless
// Communication With Rotary-Wing UAV", IEEE TWC 2019, eq. (12)).
// Weights W are in kilogram-force (kg) as in the paper's motor fit (Zeng's in N); powers in
// W; energies in J; speeds in m/s.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "skyrelay/common/names.hpp"
#include "skyrelay/common/thrust_power_fit.hpp"
#include "skyrelay/common/zeng_params.hpp"

namespace skyrelay::planner {

/// Which analytic model prices a slot's thrust: the paper's eqs. (17)-(20), the
/// physics-consistent kinematic model below, or Zeng et al.'s eq. (12).
enum class PowerModelKind { paper, kinematic, zeng };
/// The one name table of planner.power_model (scenario key, logs).
inline constexpr NameTable<PowerModelKind, 3> kPowerModelNames{
    {{"paper", PowerModelKind::paper},
     {"kinematic", PowerModelKind::kinematic},
     {"zeng", PowerModelKind::zeng}}};

/// Rotor and airframe of Zeng et al.'s eq. (12); defaults are their Table I.
using ZengParams = skyrelay::ZengParams;

/// Blade profile power in hover, P0 = delta/8 rho s A Omega^3 R^3 (U_tip = Omega R), W.
inline double zeng_blade_profile_power_w(const ZengParams& z) {
  const double u = z.tip_speed_mps;
  return z.profile_drag_coefficient / 8.0 * z.air_density_kgpm3 * z.solidity * z.disc_area_m2 * u *
         u * u;
}
/// Induced power in hover, P_i = (1 + k) W^1.5 / sqrt(2 rho A), W.
inline double zeng_induced_power_w(const ZengParams& z) {
  return (1.0 + z.induced_correction_k) * std::pow(z.weight_n, 1.5) /
         std::sqrt(2.0 * z.air_density_kgpm3 * z.disc_area_m2);
}
/// Mean rotor induced velocity in hover, v0 = sqrt(W / (2 rho A)), m/s.
inline double zeng_hover_induced_velocity_mps(const ZengParams& z) {
  return std::sqrt(z.weight_n / (2.0 * z.air_density_kgpm3 * z.disc_area_m2));
}

/// Propulsion power in straight level flight at speed V, eq. (12) of Zeng et al., W:
///   P(V) = P0 (1 + 3 V^2 / U_tip^2) + P_i (sqrt(1 + V^4 / (4 v0^4)) - V^2 / (2 v0^2))^(1/2)
///          + 1/2 d0 rho s A V^3.
/// Blade profile, induced and parasite power. It is aerodynamic power: the planner uses it as
/// the vehicle's propulsion power as Zeng et al. do (no motor or ESC efficiency), plus the
/// payload and navigation power of eq. (14). Zeng's model has no wind. Templated on the scalar
/// so that automatic differentiation passes through (zeng_power_slope_w_per_mps).
template <class T>
T zeng_power_w(const ZengParams& z, T speed_mps) {
  using std::sqrt;
  const double p0 = zeng_blade_profile_power_w(z), pi = zeng_induced_power_w(z);
  const double v0 = zeng_hover_induced_velocity_mps(z), u = z.tip_speed_mps;
  const T v2 = speed_mps * speed_mps;
  const T x = v2 / (2.0 * v0 * v0);  // V^2 / (2 v0^2)
  // sqrt(1 + x^2) - x written as 1 / (sqrt(1 + x^2) + x): no cancellation at high speed.
  const T induced = 1.0 / sqrt(sqrt(1.0 + x * x) + x);
  return p0 * (1.0 + 3.0 * v2 / (u * u)) + pi * induced +
         0.5 * z.fuselage_drag_ratio * z.air_density_kgpm3 * z.solidity * z.disc_area_m2 * v2 *
             speed_mps;
}
/// dP/dV of zeng_power_w, by forward-mode automatic differentiation, W/(m/s).
double zeng_power_slope_w_per_mps(const ZengParams& z, double speed_mps);

/// Everything the analytic power model needs. Immutable per scenario.
struct PowerParams {
  ThrustPowerFit motor;               ///< eq. (17) (paper and kinematic models)
  double frame_weight_kg = 3.25;      ///< U_w, frame with battery
  double payload_weight_kg = 0.0;     ///< R_w,d: M E_w (RIS) or A_n A_w (FDR)
  double max_thrust_kg = 17.0;        ///< T_max
  double max_speed_mps = 62.0 / 3.6;  ///< v_max
  double air_density_kgpm3 = 1.225;   ///< rho_a
  double wind_speed_mps = 2.5;        ///< v_a (average wind)
  double wind_direction_rad = 0.0;  ///< direction the wind blows towards, from +x (kinematic model)
  double drag_coefficient = 0.005;  ///< C_d
  double frame_area_m2 = 0.25;      ///< A_UAV
  double gravity_mps2 = 9.8;        ///< g
  /// Fixed payload power: M P_e + P_ct (RIS, eq. (15)) or A_n P_R^C (FDR, eq. (16)).
  double payload_fixed_power_w = 0.0;
  /// (1 + alpha) multiplying the FDR transmit power in eq. (16); 0 for the RIS.
  double relay_power_factor = 0.0;
  double navigation_power_w = 0.0;   ///< P_tr
  double battery_j = 45.0 * 3600.0;  ///< B_c
  double slot_s = 1.0;               ///< delta_t
  /// Zeng et al.'s rotor and airframe (zeng model).
  ZengParams zeng;
  /// planner.power_model: what evaluate_plan(), the benchmark and tour sizing, N_min/N_max
  /// and the SCA's energy row price slots with.
  PowerModelKind model = PowerModelKind::paper;
};

/// Wind-drag weight D_w, eq. (19), kg.
double drag_weight_kg(const PowerParams& p);
/// Speed weight S_w,d at the slot's average speed, eq. (20), kg.
double speed_weight_kg(const PowerParams& p, double speed_mps);
/// Total weight W_d, eq. (18), kg.
double total_weight_kg(const PowerParams& p, double speed_mps);
/// Thrust power P_th,d, eq. (17) at the weight of eq. (18), W.
double thrust_power_w(const PowerParams& p, double speed_mps);
/// Propulsion power of a slot flown at average speed v under `kind`, W: Zeng's eq. (12) for
/// zeng, else eq. (17) (the kinematic model needs the slot's acceleration and direction, so
/// where only a speed is known, hover and N_min/N_max, it is priced as the paper's).
double propulsion_power_w(const PowerParams& p, PowerModelKind kind, double speed_mps);
/// Power of one slot, eq. (14): P_d = P_th + P_c,d + P_tr with P_c,d the payload's power,
/// payload_fixed_power_w + relay_power_factor P_u (eqs. (15)-(16)), for a slot whose
/// propulsion draws thrust_power_w and whose FDR transmits at relay_power_w (0 for an idle
/// relay or the RIS). Every slot power of the planner is assembled here.
inline double slot_power_from_thrust_w(const PowerParams& p, double thrust_power_w,
                                       double relay_power_w) {
  return thrust_power_w + p.payload_fixed_power_w + p.relay_power_factor * relay_power_w +
         p.navigation_power_w;
}
/// Power of one slot flown at average speed v, eq. (14) with propulsion_power_w(p.model), W.
double slot_power_w(const PowerParams& p, double speed_mps, double relay_power_w);

/// Kinematic thrust weight of a body with acceleration a and velocity v (world frame):
/// the thrust vector the rotors must produce, T = m (a - g) - F_drag(v - wind), with
/// F_drag = -1/2 rho C_d A |v_rel| v_rel and g = (0, 0, -g), expressed as a weight
/// |T| / g in kg. (The exact vector form; the bound m|a - g| + |F_drag| is never smaller.)
double kinematic_weight_kg(const PowerParams& p, const Eigen::Vector3d& a_world_mps2,
                           const Eigen::Vector3d& v_world_mps);

/// Thrust power of every slot of a closed trajectory (N waypoints), W.
/// paper: eq. (17) at the slot's average speed, eq. (20).
/// zeng: Zeng's eq. (12) at the slot's average speed.
/// kinematic: eq. (17)'s motor fit at W_eff = kinematic_weight_kg(a[n], v[n]) with
/// v[n] = (q[n] - q[n-1]) / dt and a[n] = (q[n+1] - 2 q[n] + q[n-1]) / dt^2 (indices
/// modulo N: the loop is closed).
std::vector<double> slot_thrust_powers_w(const PowerParams& p, PowerModelKind kind,
                                         const std::vector<Eigen::Vector3d>& q_world_m);

/// eq. (1): N = floor(B_c / (P delta_t)) for an average power P. 0 if P > B_c / delta_t.
int slots_for_power(const PowerParams& p, double average_power_w);
/// N_max of Sec. II-C: every slot hovering (v = 0) at relay power relay_power_w. Under zeng,
/// forward flight costs less than hovering and could fly more slots, but every candidate
/// trajectory of the planner must also fit hovering, so N_max stays the hover count.
int max_slots(const PowerParams& p, double relay_power_w);
/// N_min of Sec. II-C: every slot at the costliest speed at relay power relay_power_w. That
/// is v_max for the paper's model (its power grows with speed); Zeng's P(V) falls before it
/// rises, so there it is the dearer of hover and v_max, and N_min = N_max when v_max is
/// below the speed where P(V) climbs back to the hover power.
int min_slots(const PowerParams& p, double relay_power_w);

/// Average speed in each slot of a closed trajectory: v[n] = |q[n] - q[n-1]| / delta_t,
/// with q[0] := q[N] (closed loop, C1). Since C1 forces q[1] = q[N], v[1] = 0: the
/// first slot is the take-off slot spent at the start point.
std::vector<double> slot_speeds_mps(const std::vector<Eigen::Vector3d>& q_world_m, double slot_s);

}  // namespace skyrelay::planner
