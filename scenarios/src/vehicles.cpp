#include "vehicles.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "skyrelay/common/units.hpp"
#include "skyrelay/physics/motor.hpp"
#include "skyrelay/physics/vehicle_file.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/physics_model.hpp"

namespace skyrelay::scenarios {
namespace detail {

std::vector<std::string> vehicle_names() {
  return physics::available_vehicle_names();
}

std::string resolved_vehicle(const Scenario& s) {
  if (s.uav.vehicle != "auto") return s.uav.vehicle;
  return s.payload.type == PayloadType::ris ? "mn505s" : "at4130";
}

namespace {

/// Process-wide memo of pure functions of a vehicle named in the scenario. Every scenario
/// load checks the hover margin (a BEMT solve, milliseconds), and a sweep loads thousands of
/// scenarios of the same vehicle. Vehicle and motor files are fixed for the process, so a
/// name identifies their content; the memo holds only values computed deterministically.
template <typename Key, typename Value, typename Make>
Value memo(const Key& key, Make&& make) {
  static std::mutex mutex;
  static std::map<Key, Value> cache;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(key); it != cache.end()) return it->second;
  }
  Value v = make();
  const std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(key, std::move(v)).first->second;
}

}  // namespace

HoverMargin hover_margin(const Scenario& s) {
  HoverMargin m;
  const physics::VehicleModel v = vehicle_model(s);
  m.weight_n = v.mass_kg() * v.gravity_mps2;
  // Static thrust at the cut-off voltage depends on the vehicle file and the air density only.
  m.max_thrust_n = s.physics.power == PowerSource::bemt
                       ? memo<std::pair<std::string, double>, double>(
                             {resolved_vehicle(s), s.environment.air_density_kgpm3},
                             [&] { return physics::max_collective_thrust_n(v); })
                       : physics::max_collective_thrust_n(v);
  m.vehicle = s.physics.power == PowerSource::bemt ? resolved_vehicle(s) : "uav.max_thrust_kg";
  m.thrust_to_weight = m.max_thrust_n / m.weight_n;
  return m;
}

PackAtHover pack_at_hover(const Scenario& s) {
  PackAtHover p;
  physics::VehicleModel v = vehicle_model(s);
  const physics::BatteryModel& b = v.rotorcraft.battery;
  const double thrust_n = v.mass_kg() * v.gravity_mps2 / 4.0;
  const physics::BatteryState full = physics::battery_initial_state(b, 1.0);
  p.hover_w = 4.0 * physics::static_operating_point(v.rotorcraft, thrust_n, v.air_density_kgpm3,
                                                    full.voltage_v)
                        .electrical_power_w +
              v.payload_power_w + v.navigation_power_w;
  p.loaded_v = physics::battery_loaded_voltage_v(b, full, p.hover_w);
  p.cutoff_v = b.cells_series * b.cutoff_v_per_cell;
  p.current_a = p.loaded_v > 0.0 ? p.hover_w / p.loaded_v : 0.0;
  p.capacity_ah = b.capacity_ah;
  p.c_rate = p.current_a / b.capacity_ah;
  p.cells_series = b.cells_series;
  p.cells_parallel = b.cells_parallel();
  p.resistance_ohm = b.pack_resistance_ohm();
  if (p.loaded_v > p.cutoff_v) return p;
  // The smallest pack of the same cell that holds the load: the resistance falls as 1 / Q.
  const double wh = s.uav.battery_wh;
  double lo = wh, hi = wh;
  auto holds = [&](double e_wh) {
    physics::BatteryModel m = b;
    m.capacity_ah = m.capacity_for_nominal_energy_ah(e_wh * 3600.0);
    const physics::BatteryState f = physics::battery_initial_state(m, 1.0);
    return physics::battery_loaded_voltage_v(m, f, p.hover_w) > p.cutoff_v;
  };
  while (!holds(hi) && hi < 1e6) hi *= 2.0;
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (lo + hi);
    (holds(mid) ? hi : lo) = mid;
  }
  p.min_battery_wh = hi;
  return p;
}

std::optional<std::string> unstable_manual_gains(const Scenario& s) {
  try {
    (void)controller_gains(s);
  } catch (const ScenarioError& e) {
    std::string why = e.what();
    const std::string prefix = "physics.gain_rate_1ps: ";
    if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
    return why;
  }
  return std::nullopt;
}

}  // namespace detail

std::string vehicle_name(const Scenario& s) {
  return detail::resolved_vehicle(s);
}

physics::VehicleFile vehicle_file(const Scenario& s) {
  const std::string name = detail::resolved_vehicle(s);
  try {
    return detail::memo<std::string, physics::VehicleFile>(
        name, [&] { return physics::load_vehicle_by_name(name); });
  } catch (const std::runtime_error& e) {
    throw ScenarioError(std::string("uav.vehicle: ") + e.what());
  }
}

physics::VehicleModel vehicle_model(const Scenario& s) {
  const planner::PowerParams pw = nominal_power_params(s);
  physics::VehicleModel m;
  m.frame_mass_kg = s.uav.mass_kg;
  m.payload_mass_kg = pw.payload_weight_kg;
  m.frame_side_m = std::sqrt(s.uav.frame_area_m2);
  m.frame_height_m = s.physics.frame_height_m;
  m.max_thrust_n = s.uav.max_thrust_kg * s.environment.gravity_mps2;
  m.motor_time_constant_s = s.physics.motor_time_constant_s;
  m.yaw_moment_coefficient_m = s.physics.yaw_moment_coefficient_m;
  m.rotor_radius_m = s.physics.rotor_radius_m;
  const MotorSpec& motor = s.uav.motor;
  static const std::vector<std::string> names = physics::available_motor_names();
  if (std::find(names.begin(), names.end(), motor.name) != names.end()) {
    m.motor = detail::memo<std::string, physics::MotorCurve>(
        motor.name, [&] { return physics::load_motor_curve_by_name(motor.name); });
  } else {
    // A coefficient map in the scenario: the per-motor share of that fit, tabulated.
    physics::PaperPowerFit fit{motor.c1_w_per_kg2, motor.c2_w_per_kg, motor.c3_w,
                               s.environment.gravity_mps2, 4};
    // Nodes every quarter kilogram-force of thrust, in this scenario's gravity.
    m.motor = physics::MotorCurve::tabulate_fit(motor.name, "scenario uav.motor coefficients", fit,
                                                m.max_thrust_per_motor_n(),
                                                0.25 * s.environment.gravity_mps2);
  }
  m.drag_coefficient = s.uav.drag_coefficient;
  m.frame_area_m2 = s.uav.frame_area_m2;
  m.air_density_kgpm3 = s.environment.air_density_kgpm3;
  m.rotor_drag_coefficient_spm = s.physics.rotor_drag_coefficient_spm;
  m.inflow_model = s.physics.inflow_model;
  // The FDR's transmit power varies per step: the run loop passes it to the simulator.
  m.payload_power_w = pw.payload_fixed_power_w;
  m.navigation_power_w = s.uav.navigation_power_w;
  m.battery_energy_j = pw.battery_j;
  m.gravity_mps2 = s.environment.gravity_mps2;
  m.physics_step_s = s.physics.step_s;
  m.landing_speed_mps = s.physics.landing_speed_mps;
  m.crash_tilt_rad = s.physics.crash_tilt_deg * kPi / 180.0;
  physics::FailsafeModel& fs = m.failsafe;
  fs.action = s.physics.battery_failsafe;
  fs.low_soc = s.physics.battery_low_soc;
  fs.critical_soc = s.physics.battery_critical_soc;
  fs.emergency_soc = s.physics.battery_emergency_soc;
  // Home is the mission's pad beside the BS (on the ground).
  fs.home_world_m = Eigen::Vector3d(s.base_station.position_m.x() + s.mission.pad_offset_m,
                                    s.base_station.position_m.y(), 0.0);
  fs.descent_speed_mps = s.mission.climb_speed_mps;
  fs.return_speed_mps = s.uav.max_speed_kmh / 3.6 / 2.0;  // half of v_max: power near its least
  m.power = s.physics.power;
  if (s.physics.power == PowerSource::bemt) {
    const physics::VehicleFile f = vehicle_file(s);
    m.rotorcraft = f.rotorcraft;
    // The rotors sit at the corners of the vehicle file's frame (uav.frame_area_m2 stays the
    // paper's drag reference area of table_fit).
    m.frame_side_m = f.side_m;
    // The RIS panel lies flat under the frame: a flat plate normal to body z (C_D 1.17, Hoerner,
    // Fluid-Dynamic Drag, ch. 3) of the elements' area; edge-on it adds nothing measurable.
    if (s.payload.type == PayloadType::ris) {
      const double element_side_m = s.radio.wavelength_m / 10.0;
      m.rotorcraft.drag_area_body_m2.z() +=
          1.17 * s.payload.elements * element_side_m * element_side_m;
    }
    // Capacity so that the nominal energy (full to empty at zero current) is uav.battery_wh.
    physics::BatteryModel& b = m.rotorcraft.battery;
    b.capacity_ah = b.capacity_for_nominal_energy_ah(pw.battery_j);
  }
  return m;
}

physics::ControllerGains controller_gains(const Scenario& s) {
  return controller_gains(s, vehicle_model(s));
}

physics::ControllerGains controller_gains(const Scenario& s, const physics::VehicleModel& m) {
  const double tau = physics::hover_rotor_time_constant_s(m);
  if (s.physics.gains == GainsMode::automatic) {
    physics::ControllerGains g = physics::derive_gains(tau, s.physics.controller_rate_hz);
    g.max_tilt_rad = s.physics.max_tilt_deg * kPi / 180.0;
    return g;
  }
  physics::ControllerGains g;
  g.position_1ps2 = s.physics.gain_position_1ps2;
  g.velocity_1ps = s.physics.gain_velocity_1ps;
  g.integral_1ps3 = s.physics.gain_integral_1ps3;
  g.attitude_1ps2 = s.physics.gain_attitude_1ps2;
  g.rate_1ps = s.physics.gain_rate_1ps;
  g.max_tilt_rad = s.physics.max_tilt_deg * kPi / 180.0;
  g.rate_hz = s.physics.controller_rate_hz;
  if (!physics::attitude_loop_stable(g, tau)) {
    std::ostringstream o;
    o << "physics.gain_rate_1ps: expected k_omega > tau k_R = " << tau * g.attitude_1ps2
      << " for a stable attitude loop (rotor time constant tau = " << tau << " s), got "
      << g.rate_1ps << "; or set physics.gains: auto";
    throw ScenarioError(o.str());
  }
  return g;
}

physics::WindModel wind_model(const Scenario& s) {
  physics::WindModel w;
  w.mean_speed_mps = s.environment.wind_speed_mps;
  w.direction_rad = s.environment.wind_direction_deg * kPi / 180.0;
  w.turbulence = s.environment.turbulence;
  w.turbulence_w20_mps = s.environment.turbulence_w20_mps;
  return w;
}

}  // namespace skyrelay::scenarios
