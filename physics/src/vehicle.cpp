#include "skyrelay/physics/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "skyrelay/common/units.hpp"
#include "skyrelay/physics/aero.hpp"

namespace skyrelay::physics {

double VehicleModel::arm_length_m() const {
  return frame_side_m / std::sqrt(2.0);
}

Eigen::Vector3d VehicleModel::inertia_kgm2() const {
  if (inertia_diag_kgm2) return *inertia_diag_kgm2;
  const double m = mass_kg(), a = frame_side_m, h = frame_height_m;
  // Uniform box a x a x h.
  return {m * (a * a + h * h) / 12.0, m * (a * a + h * h) / 12.0, m * (a * a + a * a) / 12.0};
}

double VehicleModel::level_accel_limit_mps2(double thrust_fraction) const {
  const double a_thrust = thrust_fraction * max_thrust_n / mass_kg();
  return a_thrust > gravity_mps2 ? std::sqrt(a_thrust * a_thrust - gravity_mps2 * gravity_mps2)
                                 : 0.0;
}

void VehicleModel::validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("VehicleModel: ") + what);
  };
  require(frame_mass_kg > 0.0, "frame_mass_kg must be > 0");
  require(payload_mass_kg >= 0.0, "payload_mass_kg must be >= 0");
  require(frame_side_m > 0.0, "frame_side_m must be > 0");
  require(frame_height_m > 0.0, "frame_height_m must be > 0");
  require(!inertia_diag_kgm2 || inertia_diag_kgm2->minCoeff() > 0.0,
          "inertia_diag_kgm2 must be > 0");
  require(max_thrust_n > 0.0, "max_thrust_n must be > 0");
  require(motor_time_constant_s >= 0.0, "motor_time_constant_s must be >= 0");
  require(yaw_moment_coefficient_m > 0.0, "yaw_moment_coefficient_m must be > 0");
  require(rotor_radius_m > 0.0, "rotor_radius_m must be > 0");
  if (power == PowerSource::table_fit) {
    require(motor.table_thrust_n.size() >= 2,
            "motor has no curve (load one with load_motor_curve)");
    try {
      (void)motor.power_w(0.0);
    } catch (const std::logic_error&) {
      throw std::invalid_argument("VehicleModel: motor curve not finalized");
    }
  }
  require(drag_coefficient >= 0.0, "drag_coefficient must be >= 0");
  require(frame_area_m2 >= 0.0, "frame_area_m2 must be >= 0");
  require(air_density_kgpm3 > 0.0, "air_density_kgpm3 must be > 0");
  require(rotor_drag_coefficient_spm >= 0.0, "rotor_drag_coefficient_spm must be >= 0");
  require(inflow_efficiency > 0.0, "inflow_efficiency must be > 0");
  require(payload_power_w >= 0.0, "payload_power_w must be >= 0");
  require(navigation_power_w >= 0.0, "navigation_power_w must be >= 0");
  require(battery_energy_j > 0.0, "battery_energy_j must be > 0");
  const FailsafeModel& f = failsafe;
  require(f.emergency_soc >= 0.0 && f.emergency_soc <= f.critical_soc &&
              f.critical_soc <= f.low_soc && f.low_soc < 1.0,
          "failsafe levels must satisfy 0 <= emergency <= critical <= low < 1");
  require(f.descent_speed_mps > 0.0 && f.return_speed_mps > 0.0, "failsafe speeds must be > 0");
  require(gravity_mps2 > 0.0, "gravity_mps2 must be > 0");
  require(landing_speed_mps > 0.0, "landing_speed_mps must be > 0");
  require(crash_tilt_rad > 0.0, "crash_tilt_rad must be > 0");
  if (power == PowerSource::bemt) {
    try {
      rotorcraft.rotor.blade.validate();
      rotorcraft.motor.validate();
      rotorcraft.battery.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("VehicleModel: ") + e.what());
    }
    require(rotorcraft.drag_area_body_m2.minCoeff() >= 0.0, "drag areas must be >= 0");
  }
  require(physics_step_s > 0.0, "physics_step_s must be > 0");
}

Eigen::Vector3d drag_world_n(const VehicleModel& m, const Eigen::Matrix3d& R_world_body,
                             const Eigen::Vector3d& v_rel_world_mps) {
  if (m.power != PowerSource::bemt) {
    return body_drag_n(v_rel_world_mps, m.air_density_kgpm3, m.drag_coefficient, m.frame_area_m2);
  }
  const Eigen::Vector3d v_b = R_world_body.transpose() * v_rel_world_mps;
  const Eigen::Vector3d f_b =
      -0.5 * m.air_density_kgpm3 * v_b.norm() * m.rotorcraft.drag_area_body_m2.cwiseProduct(v_b);
  return R_world_body * f_b;
}

double table_fit_motor_power_w(const VehicleModel& m, double thrust_n,
                               const Eigen::Vector3d& v_rel_body_mps) {
  double p = m.motor.power_w(thrust_n);
  if (m.inflow_model && thrust_n > 0.0) {
    const MomentumInflow in =
        momentum_inflow(thrust_n, kPi * m.rotor_radius_m * m.rotor_radius_m, m.air_density_kgpm3,
                        v_rel_body_mps.z(), std::hypot(v_rel_body_mps.x(), v_rel_body_mps.y()));
    p = std::max(0.0, p - (in.ideal_hover_power_w - in.ideal_power_w) / m.inflow_efficiency);
  }
  return p;
}

}  // namespace skyrelay::physics
