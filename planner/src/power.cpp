#include "skyrelay/planner/power.hpp"

#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>

namespace skyrelay::planner {

double zeng_power_slope_w_per_mps(const ZengParams& z, double speed_mps) {
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
  return zeng_power_w(z, Dual(speed_mps, 1, 0)).derivatives()[0];
}

double drag_weight_kg(const PowerParams& p) {
  return p.air_density_kgpm3 * p.wind_speed_mps * p.wind_speed_mps * p.drag_coefficient *
         p.frame_area_m2 / (2.0 * p.gravity_mps2);
}

double speed_weight_kg(const PowerParams& p, double speed_mps) {
  const double spare_kg =
      p.max_thrust_kg - p.frame_weight_kg - drag_weight_kg(p) - p.payload_weight_kg;
  return spare_kg * speed_mps / p.max_speed_mps;
}

double total_weight_kg(const PowerParams& p, double speed_mps) {
  return p.frame_weight_kg + drag_weight_kg(p) + p.payload_weight_kg +
         speed_weight_kg(p, speed_mps);
}

double thrust_power_w(const PowerParams& p, double speed_mps) {
  return p.motor.power_w(total_weight_kg(p, speed_mps));
}

double propulsion_power_w(const PowerParams& p, PowerModelKind kind, double speed_mps) {
  switch (kind) {
    case PowerModelKind::zeng:
      return zeng_power_w(p.zeng, speed_mps);
    case PowerModelKind::physics: {
      // Only a speed is known: the dearest heading against the wind.
      double worst = 0.0;
      for (int h = 0; h < 16; ++h) {
        const double psi = 2.0 * 3.14159265358979323846 * h / 16.0;
        const Eigen::Vector3d v(speed_mps * std::cos(psi), speed_mps * std::sin(psi), 0.0);
        worst = std::max(worst, physics_thrust_power_w(p, v, Eigen::Vector3d::Zero().eval()));
      }
      return worst;
    }
    case PowerModelKind::paper:
    case PowerModelKind::kinematic:
      break;
  }
  return thrust_power_w(p, speed_mps);
}

double slot_power_w(const PowerParams& p, double speed_mps, double relay_power_w) {
  return slot_power_from_thrust_w(p, propulsion_power_w(p, p.model, speed_mps), relay_power_w);
}

int slots_for_power(const PowerParams& p, double average_power_w) {
  const double n = std::floor(p.battery_j / (average_power_w * p.slot_s));
  return n > 0.0 ? static_cast<int>(n) : 0;
}

int max_slots(const PowerParams& p, double relay_power_w) {
  return slots_for_power(p, slot_power_w(p, 0.0, relay_power_w));
}

int min_slots(const PowerParams& p, double relay_power_w) {
  // P(V) has one minimum (Zeng) or grows (paper), so its maximum on [0, v_max] is at an end.
  return slots_for_power(p, std::max(slot_power_w(p, p.max_speed_mps, relay_power_w),
                                     slot_power_w(p, 0.0, relay_power_w)));
}

std::vector<double> slot_speeds_mps(const std::vector<Eigen::Vector3d>& q_world_m, double slot_s) {
  const std::size_t n = q_world_m.size();
  std::vector<double> v(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& prev = q_world_m[i == 0 ? n - 1 : i - 1];
    v[i] = (q_world_m[i] - prev).norm() / slot_s;
  }
  return v;
}

std::vector<double> slot_accelerations_mps2(const std::vector<Eigen::Vector3d>& q_world_m,
                                            double slot_s) {
  const std::size_t n = q_world_m.size();
  std::vector<double> a(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& prev = q_world_m[(i + n - 1) % n];
    const Eigen::Vector3d& next = q_world_m[(i + 1) % n];
    a[i] = (next - 2.0 * q_world_m[i] + prev).norm() / (slot_s * slot_s);
  }
  return a;
}

double kinematic_weight_kg(const PowerParams& p, const Eigen::Vector3d& a_world_mps2,
                           const Eigen::Vector3d& v_world_mps) {
  const double mass_kg = p.frame_weight_kg + p.payload_weight_kg;
  const Eigen::Vector3d wind(p.wind_speed_mps * std::cos(p.wind_direction_rad),
                             p.wind_speed_mps * std::sin(p.wind_direction_rad), 0.0);
  const Eigen::Vector3d v_rel = v_world_mps - wind;
  const Eigen::Vector3d drag_n =
      -0.5 * p.air_density_kgpm3 * p.drag_coefficient * p.frame_area_m2 * v_rel.norm() * v_rel;
  const Eigen::Vector3d gravity(0.0, 0.0, -p.gravity_mps2);
  const Eigen::Vector3d thrust_n = mass_kg * (a_world_mps2 - gravity) - drag_n;
  return thrust_n.norm() / p.gravity_mps2;
}

std::vector<double> slot_thrust_powers_w(const PowerParams& p, PowerModelKind kind,
                                         const std::vector<Eigen::Vector3d>& q_world_m) {
  const std::size_t n = q_world_m.size();
  std::vector<double> out(n, 0.0);
  if (kind != PowerModelKind::kinematic && kind != PowerModelKind::physics) {
    const std::vector<double> v = slot_speeds_mps(q_world_m, p.slot_s);
    for (std::size_t i = 0; i < n; ++i) out[i] = propulsion_power_w(p, kind, v[i]);
    return out;
  }
  const double dt = p.slot_s;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& prev = q_world_m[(i + n - 1) % n];
    const Eigen::Vector3d& next = q_world_m[(i + 1) % n];
    const Eigen::Vector3d v = (q_world_m[i] - prev) / dt;
    const Eigen::Vector3d a = (next - 2.0 * q_world_m[i] + prev) / (dt * dt);
    out[i] = kind == PowerModelKind::physics ? physics_thrust_power_w(p, v, a)
                                             : p.motor.power_w(kinematic_weight_kg(p, a, v));
  }
  return out;
}

}  // namespace skyrelay::planner
