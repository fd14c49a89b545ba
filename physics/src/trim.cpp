#include "skyrelay/physics/trim.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "skyrelay/physics/aero.hpp"

namespace skyrelay::physics {
namespace {

// Rotor speed with thrust T(omega) = thrust_n at the given inflow. T grows about as omega^2 at
// fixed advance ratios, so omega <- omega sqrt(T_needed / T) converges in a few steps; a
// bracketed bisection takes over if it does not (stall, odd inflow).
template <class Loads>
double rotor_speed_for_thrust(const Loads& rotor_loads, double thrust_n, double axial_mps,
                              double edgewise_mps, double omega_start) {
  double omega = omega_start;
  for (int i = 0; i < 40; ++i) {
    const double t = rotor_loads(omega, axial_mps, edgewise_mps).thrust_n;
    if (std::abs(t - thrust_n) <= 1e-10 * thrust_n) return omega;
    if (!(t > 0.0)) break;
    omega *= std::sqrt(thrust_n / t);
  }
  double lo = 1.0, hi = 4.0 * omega_start;
  while (rotor_loads(hi, axial_mps, edgewise_mps).thrust_n < thrust_n && hi < 1e5) hi *= 2;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (rotor_loads(mid, axial_mps, edgewise_mps).thrust_n < thrust_n ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

SteadyFlight steady_flight(const VehicleModel& m, double airspeed_mps, double load_factor,
                           const RotorTable* table) {
  if (!(airspeed_mps >= 0.0) || !std::isfinite(airspeed_mps) || !(load_factor > 0.0) ||
      !std::isfinite(load_factor)) {
    throw std::invalid_argument("steady_flight: airspeed must be >= 0 and load factor > 0");
  }
  const bool bemt = m.power == PowerSource::bemt;
  auto loads_at = [&](double omega_radps, double axial_mps, double edgewise_mps) {
    return table ? table->loads(omega_radps, axial_mps, edgewise_mps)
                 : rotor_loads(m.rotorcraft.rotor, omega_radps, axial_mps, edgewise_mps,
                               m.air_density_kgpm3);
  };
  const double weight_n = load_factor * m.mass_kg() * m.gravity_mps2;
  const Eigen::Vector3d v_rel(airspeed_mps, 0.0, 0.0);
  SteadyFlight out;
  double theta = 0.0, delta = 0.0;  // disc tilt; angle of the rotor force behind the disc normal
  double omega = 0.0;
  RotorLoads loads;
  for (int it = 0; it < 100; ++it) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d f_req = Eigen::Vector3d(0.0, 0.0, weight_n) - drag_world_n(m, R, v_rel);
    const Eigen::Vector3d v_b = R.transpose() * v_rel;
    const double axial = v_b.z(), edgewise = std::hypot(v_b.x(), v_b.y());
    const double thrust = 0.25 * f_req.norm() * std::cos(delta);
    if (bemt) {
      if (omega == 0.0) {  // first round: the static speed scaled from one evaluation
        const double w0 = 500.0;
        const double t0 = loads_at(w0, 0.0, 0.0).thrust_n;
        omega = w0 * std::sqrt(thrust / t0);
      }
      omega = rotor_speed_for_thrust(loads_at, thrust, axial, edgewise, omega);
      loads = loads_at(omega, axial, edgewise);
      delta = std::atan2(loads.h_force_n, loads.thrust_n);
      out.motors_power_w = 0.0;
    } else {
      loads = RotorLoads{};
      loads.thrust_n = thrust;
      out.motors_power_w = 4.0 * table_fit_motor_power_w(m, thrust, v_b);
    }
    const double theta_new = std::atan2(f_req.x(), f_req.z()) + delta;
    out.tilt_rad = theta_new;
    out.thrust_per_rotor_n = thrust;
    const bool converged = std::abs(theta_new - theta) < 1e-12;
    theta = theta_new;
    if (converged) break;
  }
  if (bemt) {
    const BldcModel& mo = m.rotorcraft.motor;
    const double k = mo.torque_constant_nm_per_a();
    const double i = loads.torque_nm / k + mo.no_load_current_a;
    const double u = k * omega + i * mo.winding_resistance_ohm;
    const BatteryModel& b = m.rotorcraft.battery;
    out.omega_radps = omega;
    out.shaft_power_w = 4.0 * loads.shaft_power_w;
    out.motors_power_w = 4.0 * u * i / mo.esc_efficiency;
    out.saturated = i > mo.max_current_a || u > b.cells_series * b.cutoff_v_per_cell;
  }
  return out;
}

std::vector<double> steady_flight_power_table_w(const VehicleModel& m,
                                                const std::vector<double>& airspeeds_mps,
                                                const std::vector<double>& load_factors,
                                                const RotorTable* table) {
  std::vector<double> out;
  out.reserve(airspeeds_mps.size() * load_factors.size());
  for (double v : airspeeds_mps) {
    for (double n : load_factors) out.push_back(steady_flight(m, v, n, table).motors_power_w);
  }
  return out;
}

double usable_battery_energy_j(const VehicleModel& m, double p_w, double dt_s) {
  if (m.power != PowerSource::bemt) return m.battery_energy_j;
  if (!(p_w > 0.0) || !(dt_s > 0.0)) {
    throw std::invalid_argument("usable_battery_energy_j: load and step must be > 0");
  }
  return battery_usable_energy_j(m.rotorcraft.battery, p_w, dt_s);
}

}  // namespace skyrelay::physics
