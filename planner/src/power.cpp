#include "skyrelay/planner/power.hpp"

#include <cmath>

namespace skyrelay::planner {

MotorFit motor_mn505s_kv320() { return {"MN505S_KV320", 4.0, 86.0, -21.2}; }
MotorFit motor_at4130_kv230() { return {"AT4130_KV230", 10.5, -46.0, 744.0}; }

double drag_weight_kg(const PowerParams& p) {
  return p.air_density_kgpm3 * p.wind_speed_mps * p.wind_speed_mps * p.drag_coefficient *
         p.frame_area_m2 / (2.0 * p.gravity_mps2);
}

double speed_weight_kg(const PowerParams& p, double speed_mps) {
  const double spare_kg = p.max_thrust_kg - p.frame_weight_kg - drag_weight_kg(p) - p.payload_weight_kg;
  return spare_kg * speed_mps / p.max_speed_mps;
}

double total_weight_kg(const PowerParams& p, double speed_mps) {
  return p.frame_weight_kg + drag_weight_kg(p) + p.payload_weight_kg + speed_weight_kg(p, speed_mps);
}

double thrust_power_w(const PowerParams& p, double speed_mps) {
  const double w = total_weight_kg(p, speed_mps);
  return p.motor.c1_w_per_kg2 * w * w + p.motor.c2_w_per_kg * w + p.motor.c3_w;
}

double slot_power_w(const PowerParams& p, double speed_mps, double relay_power_w) {
  return thrust_power_w(p, speed_mps) + p.payload_fixed_power_w +
         p.relay_power_factor * relay_power_w + p.navigation_power_w;
}

int slots_for_power(const PowerParams& p, double average_power_w) {
  const double n = std::floor(p.battery_j / (average_power_w * p.slot_s));
  return n > 0.0 ? static_cast<int>(n) : 0;
}

int max_slots(const PowerParams& p, double relay_power_w) {
  return slots_for_power(p, slot_power_w(p, 0.0, relay_power_w));
}

int min_slots(const PowerParams& p, double relay_power_w) {
  return slots_for_power(p, slot_power_w(p, p.max_speed_mps, relay_power_w));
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

}  // namespace skyrelay::planner
