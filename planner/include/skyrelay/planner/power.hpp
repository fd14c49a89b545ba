#pragma once
// UAV power consumption model of the paper, Sec. II-C, eqs. (14)-(20) and eq. (1), and
// Zeng, Xu and Zhang's rotary-wing propulsion power ("Energy Minimization for Wireless
// Communication With Rotary-Wing UAV", IEEE TWC 2019, eq. (12)).
// Weights W are in kilogram-force (kg) as in the paper's motor fit (Zeng's in N); powers in
// W; energies in J; speeds in m/s.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>
#include <vector>

#include "skyrelay/common/names.hpp"
#include "skyrelay/common/thrust_power_fit.hpp"
#include "skyrelay/common/zeng_params.hpp"

namespace skyrelay::planner {

/// Which model prices a slot's thrust: the paper's eqs. (17)-(20), the kinematic model below,
/// Zeng et al.'s eq. (12), or the vehicle's own steady-flight power (physics: SteadyPowerTable,
/// tabulated from the rotor, motor and drag models of the flight).
enum class PowerModelKind { paper, kinematic, zeng, physics };
/// The one name table of planner.power_model (scenario key, logs).
inline constexpr NameTable<PowerModelKind, 4> kPowerModelNames{
    {{"paper", PowerModelKind::paper},
     {"kinematic", PowerModelKind::kinematic},
     {"zeng", PowerModelKind::zeng},
     {"physics", PowerModelKind::physics}}};

/// The vehicle's steady-flight electrical power of its four motors [W] versus airspeed V and
/// load factor n = |a + g e_z| / g (physics::steady_flight, computed by scenarios at load time
/// so that the planner knows nothing of physics). Grid: V_i = i speed_step_mps (i < speeds),
/// n_j = load_min + j load_step (j < loads); power_w[i * loads + j].
struct SteadyPowerTable {
  double speed_step_mps = 1.0;
  int speeds = 0;
  double load_min = 0.5;
  double load_step = 0.125;
  int loads = 0;
  std::vector<double> power_w;

  bool empty() const { return power_w.empty(); }
};

namespace detail {
// Catmull-Rom segment through p1 (t = 0) and p2 (t = 1) with end slopes (p2 - p0) / 2 and
// (p3 - p1) / 2: C1 across cells. Beyond [0, 1] (only at the table's edges) it continues
// linearly with the end slope, so extrapolation never turns back. The knot values V are plain
// numbers along V and carry derivatives along n (V = T there).
template <class V, class T>
T catmull_rom(const V& p0, const V& p1, const V& p2, const V& p3, const T& t) {
  const V m1 = 0.5 * (p2 - p0), m2 = 0.5 * (p3 - p1);
  if (t < 0.0) return p1 + m1 * t;
  if (t > 1.0) return p2 + m2 * (t - 1.0);
  const T t2 = t * t, t3 = t2 * t;
  return (2.0 * t3 - 3.0 * t2 + 1.0) * p1 + (t3 - 2.0 * t2 + t) * m1 + (-2.0 * t3 + 3.0 * t2) * p2 +
         (t3 - t2) * m2;
}
// Cell index in [0, count - 2] and the local coordinate in it (outside [0, 1] beyond the grid).
inline double scalar_value(double x) {
  return x;
}
template <class D>
double scalar_value(const Eigen::AutoDiffScalar<D>& x) {
  return x.value();
}
template <class T>
int grid_cell(const T& u, int count, T& t) {
  const double base = std::floor(std::max(scalar_value(u), 0.0));
  const int i = std::clamp(static_cast<int>(base), 0, count - 2);
  t = u - static_cast<double>(i);
  return i;
}
}  // namespace detail

/// Power [W] at airspeed V [m/s] and load factor n by bicubic Catmull-Rom interpolation of the
/// table (C1, so the SCA's gradients are continuous; end points extended linearly). Templated
/// on the scalar for automatic differentiation.
template <class T>
T steady_power_w(const SteadyPowerTable& tab, const T& airspeed_mps, const T& load_factor) {
  const int ns = tab.speeds, nl = tab.loads;
  auto at = [&](int i, int j) {  // linear ghost points beyond the grid keep the end slopes
    auto row = [&](int ii, int jj) { return tab.power_w[static_cast<std::size_t>(ii * nl + jj)]; };
    auto col = [&](int ii, int jj) {
      if (jj < 0) return 2.0 * row(ii, 0) - row(ii, 1);
      if (jj >= nl) return 2.0 * row(ii, nl - 1) - row(ii, nl - 2);
      return row(ii, jj);
    };
    if (i < 0) return 2.0 * col(0, j) - col(1, j);
    if (i >= ns) return 2.0 * col(ns - 1, j) - col(ns - 2, j);
    return col(i, j);
  };
  T tv, tl;
  const int i = detail::grid_cell(T(airspeed_mps / tab.speed_step_mps), ns, tv);
  const int j = detail::grid_cell(T((load_factor - tab.load_min) / tab.load_step), nl, tl);
  // Along V on the four load rows around n, then along n.
  T r[4];
  for (int d = 0; d < 4; ++d) {
    const int jj = j - 1 + d;
    r[d] = detail::catmull_rom(at(i - 1, jj), at(i, jj), at(i + 1, jj), at(i + 2, jj), tv);
  }
  return detail::catmull_rom(r[0], r[1], r[2], r[3], tl);
}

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
  /// a_max of the slot waypoints (uav.max_accel_mps2; trajectory.hpp FlightLimits). Infinite:
  /// the paper's planner, whose velocity may jump at a slot boundary.
  double max_accel_mps2 = 1e300;
  double air_density_kgpm3 = 1.225;  ///< rho_a
  double wind_speed_mps = 2.5;       ///< v_a (average wind)
  double wind_direction_rad = 0.0;  ///< direction the wind blows towards, from +x (kinematic model)
  double drag_coefficient = 0.005;  ///< C_d
  double frame_area_m2 = 0.25;      ///< A_UAV
  double gravity_mps2 = 9.8;        ///< g
  /// Fixed payload power: M P_e + P_ct (RIS, eq. (15)) or A_n P_R^C (FDR, eq. (16)).
  double payload_fixed_power_w = 0.0;
  /// (1 + alpha) multiplying the FDR transmit power in eq. (16); 0 for the RIS.
  double relay_power_factor = 0.0;
  double navigation_power_w = 0.0;  ///< P_tr
  /// The energy a plan may use [J]: B_c less planner.energy_reserve_fraction, and for the
  /// physics model only the share the pack delivers until its cut-off at the hover load
  /// (scenarios::power_params). Every C3/C4 check of the planner is against this.
  double battery_j = 45.0 * 3600.0;
  double battery_nominal_j = 45.0 * 3600.0;  ///< B_c as given (uav.battery_wh), for reports
  double slot_s = 1.0;                       ///< delta_t
  /// Zeng et al.'s rotor and airframe (zeng model).
  ZengParams zeng;
  /// The vehicle's steady-flight power (physics model; empty otherwise).
  SteadyPowerTable steady;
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
/// where only a speed is known, hover and N_min/N_max, it is priced as the paper's). physics:
/// unaccelerated flight at ground speed v in the dearest of 16 headings against the wind.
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

/// Load factor n = |a + g e_z| / g of a body accelerating at a (world frame).
template <class T>
T load_factor(const Eigen::Matrix<T, 3, 1>& a_world_mps2, double gravity_mps2) {
  using std::sqrt;
  const T az = a_world_mps2.z() + gravity_mps2;
  return sqrt(a_world_mps2.x() * a_world_mps2.x() + a_world_mps2.y() * a_world_mps2.y() + az * az) /
         gravity_mps2;
}
/// Motor power of a slot under the physics model [W]: steady_power_w at the airspeed
/// |v - wind| (smoothed to sqrt(|v - wind|^2 + eps^2), differentiable in hover) and the load
/// factor of the slot's acceleration. The body drag is inside the table (trimmed at that
/// airspeed); the acceleration's direction against the airspeed is not (the table is trimmed
/// with the effective weight n m g vertical), a second-order effect at the planner's
/// accelerations.
template <class T>
T physics_thrust_power_w(const PowerParams& p, const Eigen::Matrix<T, 3, 1>& v_world_mps,
                         const Eigen::Matrix<T, 3, 1>& a_world_mps2, double eps_mps = 1e-3) {
  using std::sqrt;
  const T vx = v_world_mps.x() - p.wind_speed_mps * std::cos(p.wind_direction_rad);
  const T vy = v_world_mps.y() - p.wind_speed_mps * std::sin(p.wind_direction_rad);
  const T vz = v_world_mps.z();
  const T air = sqrt(vx * vx + vy * vy + vz * vz + eps_mps * eps_mps);
  return steady_power_w(p.steady, air, load_factor(a_world_mps2, p.gravity_mps2));
}

/// Thrust power of every slot of a closed trajectory (N waypoints), W.
/// paper: eq. (17) at the slot's average speed, eq. (20).
/// zeng: Zeng's eq. (12) at the slot's average speed.
/// kinematic: eq. (17)'s motor fit at W_eff = kinematic_weight_kg(a[n], v[n]) with
/// v[n] = (q[n] - q[n-1]) / dt and a[n] = (q[n+1] - 2 q[n] + q[n-1]) / dt^2 (indices
/// modulo N: the loop is closed).
/// physics: physics_thrust_power_w(v[n], a[n]) with the same differences.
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
/// Acceleration at each waypoint of a closed trajectory as its second difference,
/// a[n] = |q[n+1] - 2 q[n] + q[n-1]| / delta_t^2 [m/s^2], indices cyclic (the flight starts
/// and ends at rest above the BS): what uav.max_accel_mps2 bounds in every plan.
std::vector<double> slot_accelerations_mps2(const std::vector<Eigen::Vector3d>& q_world_m,
                                            double slot_s);

}  // namespace skyrelay::planner
