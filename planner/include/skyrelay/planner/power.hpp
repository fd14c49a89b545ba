#pragma once
// UAV power consumption model of the paper, Sec. II-C, eqs. (14)-(20) and eq. (1).
// Weights W are in kilogram-force (kg) as in the paper's motor fit; powers in W;
// energies in J; speeds in m/s.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace skyrelay::planner {

/// Fitted thrust power of one motor set, eq. (17): P_th = c1 W^2 + c2 W + c3 (W in kg).
struct MotorFit {
  std::string name;
  double c1_w_per_kg2 = 0.0;
  double c2_w_per_kg = 0.0;
  double c3_w = 0.0;
};

/// T-MOTOR MN505-s KV320 (Table I; the paper's RIS motors).
MotorFit motor_mn505s_kv320();
/// T-MOTOR AT4130 KV230 (Table I; the paper's FDR motors).
MotorFit motor_at4130_kv230();

/// Which analytic model prices a slot's thrust: the paper's eqs. (17)-(20), or the
/// physics-consistent kinematic model below.
enum class PowerModelKind { paper, kinematic };

/// Everything the analytic power model needs. Immutable per scenario.
struct PowerParams {
  MotorFit motor;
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
  /// planner.power_model: what evaluate_plan() prices slots with. The SCA's energy
  /// constraint is the paper model's (Algorithm 1 with `kinematic` is refused).
  PowerModelKind model = PowerModelKind::paper;
};

/// Wind-drag weight D_w, eq. (19), kg.
double drag_weight_kg(const PowerParams& p);
/// Speed weight S_w,d at the slot's average speed, eq. (20), kg.
double speed_weight_kg(const PowerParams& p, double speed_mps);
/// Total weight W_d, eq. (18), kg.
double total_weight_kg(const PowerParams& p, double speed_mps);
/// Thrust power P_th,d, eq. (17), W.
double thrust_power_w(const PowerParams& p, double speed_mps);
/// Power of one slot, eq. (14): P_th + P_c,d + P_tr, with the FDR's transmit
/// power relay_power_w of that slot (0 for an idle relay or the RIS).
double slot_power_w(const PowerParams& p, double speed_mps, double relay_power_w);

/// Kinematic thrust weight of a body with acceleration a and velocity v (world frame):
/// the thrust vector the rotors must produce, T = m (a - g) - F_drag(v - wind), with
/// F_drag = -1/2 rho C_d A |v_rel| v_rel and g = (0, 0, -g), expressed as a weight
/// |T| / g in kg. (The exact vector form; the bound m|a - g| + |F_drag| is never smaller.)
double kinematic_weight_kg(const PowerParams& p, const Eigen::Vector3d& a_world_mps2,
                           const Eigen::Vector3d& v_world_mps);

/// Thrust power of every slot of a closed trajectory (N waypoints), W.
/// paper: eq. (17) at the slot's average speed, eq. (20).
/// kinematic: eq. (17)'s motor fit at W_eff = kinematic_weight_kg(a[n], v[n]) with
/// v[n] = (q[n] - q[n-1]) / dt and a[n] = (q[n+1] - 2 q[n] + q[n-1]) / dt^2 (indices
/// modulo N: the loop is closed).
std::vector<double> slot_thrust_powers_w(const PowerParams& p, PowerModelKind kind,
                                         const std::vector<Eigen::Vector3d>& q_world_m);

/// eq. (1): N = floor(B_c / (P delta_t)) for an average power P. 0 if P > B_c / delta_t.
int slots_for_power(const PowerParams& p, double average_power_w);
/// N_max of Sec. II-C: every slot hovering (v = 0) at relay power relay_power_w.
int max_slots(const PowerParams& p, double relay_power_w);
/// N_min of Sec. II-C: every slot at v_max at relay power relay_power_w.
int min_slots(const PowerParams& p, double relay_power_w);

/// Average speed in each slot of a closed trajectory: v[n] = |q[n] - q[n-1]| / delta_t,
/// with q[0] := q[N] (closed loop, C1). Since C1 forces q[1] = q[N], v[1] = 0: the
/// first slot is the take-off slot spent at the start point.
std::vector<double> slot_speeds_mps(const std::vector<Eigen::Vector3d>& q_world_m, double slot_s);

}  // namespace skyrelay::planner
