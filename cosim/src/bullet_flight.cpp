// The rigid-body flight engine: physics::Simulator (Bullet) flying the plan.

#include <algorithm>
#include <cmath>

#include "physics_model.hpp"
#include "skyrelay/common/rng.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/flight.hpp"
#include "skyrelay/physics/motor.hpp"
#include "skyrelay/scenarios/model.hpp"

namespace skyrelay::cosim {
namespace detail {

physics::VehicleModel vehicle_model(const scenarios::Scenario& s) {
  const planner::PowerParams pw = scenarios::power_params(s);
  physics::VehicleModel m;
  m.frame_mass_kg = s.uav.mass_kg;
  m.payload_mass_kg = pw.payload_weight_kg;
  m.frame_side_m = std::sqrt(s.uav.frame_area_m2);
  m.frame_height_m = s.physics.frame_height_m;
  m.max_thrust_n = s.uav.max_thrust_kg * s.environment.gravity_mps2;
  m.motor_time_constant_s = s.physics.motor_time_constant_s;
  m.yaw_moment_coefficient_m = s.physics.yaw_moment_coefficient_m;
  m.rotor_radius_m = s.physics.rotor_radius_m;
  const scenarios::MotorSpec& motor = s.uav.motor;
  const auto names = physics::available_motor_names();
  if (std::find(names.begin(), names.end(), motor.name) != names.end()) {
    m.motor = physics::load_motor_curve_by_name(motor.name);
  } else {
    // A coefficient map in the scenario: the per-motor share of that fit, tabulated.
    physics::PaperPowerFit fit{motor.c1_w_per_kg2, motor.c2_w_per_kg, motor.c3_w,
                               s.environment.gravity_mps2, 4};
    m.motor = physics::MotorCurve::tabulate_fit(motor.name, "scenario uav.motor coefficients", fit,
                                                m.max_thrust_per_motor_n(), 0.25 * 9.8);
  }
  m.drag_coefficient = s.uav.drag_coefficient;
  m.frame_area_m2 = s.uav.frame_area_m2;
  m.air_density_kgpm3 = s.environment.air_density_kgpm3;
  m.rotor_drag_coefficient_spm = s.physics.rotor_drag_coefficient_spm;
  m.inflow_model = s.physics.inflow_model;
  // The FDR's transmit power varies per step; the run loop adds (1 + alpha) P_u dt itself.
  m.payload_power_w = pw.payload_fixed_power_w;
  m.navigation_power_w = s.uav.navigation_power_w;
  m.battery_energy_j = pw.battery_j;
  m.gravity_mps2 = s.environment.gravity_mps2;
  m.physics_step_s = s.physics.step_s;
  return m;
}

physics::ControllerGains controller_gains(const scenarios::Scenario& s) {
  physics::ControllerGains g;
  g.position_1ps2 = s.physics.gain_position_1ps2;
  g.velocity_1ps = s.physics.gain_velocity_1ps;
  g.integral_1ps3 = s.physics.gain_integral_1ps3;
  g.attitude_1ps2 = s.physics.gain_attitude_1ps2;
  g.rate_1ps = s.physics.gain_rate_1ps;
  g.max_tilt_rad = s.physics.max_tilt_deg * kPi / 180.0;
  g.rate_hz = s.physics.controller_rate_hz;
  return g;
}

physics::WindModel wind_model(const scenarios::Scenario& s) {
  physics::WindModel w;
  w.mean_speed_mps = s.environment.wind_speed_mps;
  w.direction_rad = s.environment.wind_direction_deg * kPi / 180.0;
  w.turbulence = s.environment.turbulence;
  w.turbulence_w20_mps = s.environment.turbulence_w20_mps;
  return w;
}

}  // namespace detail

namespace {

// Physics waypoint m is reached at t = m delta_t. Planner slot n runs from q[n-1] to q[n]
// (q[-1] = q[N-1], closed loop), so the waypoints are q[N-1], q[0], ..., q[N-1]: slot n is
// flown between waypoint n and n+1.
std::vector<Eigen::Vector3d> physics_waypoints(const planner::Plan& plan) {
  std::vector<Eigen::Vector3d> w;
  w.reserve(plan.position_m.size() + 1);
  w.push_back(plan.position_m.back());
  w.insert(w.end(), plan.position_m.begin(), plan.position_m.end());
  return w;
}

class BulletFlight final : public FlightEngine {
 public:
  BulletFlight(const scenarios::Scenario& s, const planner::Plan& plan)
      : n_slots_(static_cast<int>(plan.position_m.size())),
        sim_(detail::vehicle_model(s), detail::controller_gains(s), detail::wind_model(s),
             physics::Reference(physics_waypoints(plan), plan.slot_s,
                                s.physics.max_reference_accel_mps2),
             derive_seed(s.seed, 1)) {
    update();
  }
  const char* name() const override { return "bullet"; }
  bool rigid_body() const override { return true; }
  const FlightSample& state() const override { return state_; }
  void step() override {
    sim_.step();
    update();
  }
  double duration_s() const override { return sim_.reference().duration_s(); }
  int slot_at(double t_s) const override {
    const std::vector<double>& t = sim_.reference().waypoint_times_s();
    const auto it = std::upper_bound(t.begin(), t.end(), t_s);
    const int n = static_cast<int>(it - t.begin()) - 1;
    return std::clamp(n, 0, n_slots_ - 1);
  }

 private:
  void update() {
    const physics::VehicleState& v = sim_.state();
    state_.t_s = v.t_s;
    state_.p_world_m = v.p_world_m;
    state_.v_world_mps = v.v_world_mps;
    state_.reference_p_world_m = v.p_ref_world_m;
    state_.power_w = v.power_w;
    state_.energy_j = v.energy_j;
    state_.q_world_body = v.q_world_body;
    state_.omega_body_radps = v.omega_body_radps;
    state_.motor_thrust_n = v.motor_thrust_n;
    state_.motor_power_w = v.motor_power_w;
    state_.battery_depleted = v.battery_depleted;
    state_.depleted_at_s = v.depletion_time_s;
  }

  int n_slots_;
  physics::Simulator sim_;
  FlightSample state_;
};

}  // namespace

std::unique_ptr<FlightEngine> make_flight_engine(const scenarios::Scenario& s,
                                                 const planner::Plan& plan) {
  if (s.physics.engine == "kinematic")
    return std::make_unique<KinematicFlight>(plan, s.physics.step_s);
  if (s.physics.engine == "bullet") return std::make_unique<BulletFlight>(s, plan);
  throw scenarios::ScenarioError("physics.engine: expected kinematic|bullet, got '" +
                                 s.physics.engine + "'");
}

}  // namespace skyrelay::cosim
