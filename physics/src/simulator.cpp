#include "skyrelay/physics/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "skyrelay/common/units.hpp"
#include "skyrelay/physics/mixer.hpp"
#include "skyrelay/physics/rigid_body.hpp"

namespace skyrelay::physics {

namespace {

int controller_divider(const VehicleModel& model, const ControllerGains& gains) {
  if (!(gains.rate_hz > 0.0)) throw std::invalid_argument("ControllerGains: rate_hz must be > 0");
  const double ratio = 1.0 / (gains.rate_hz * model.physics_step_s);
  const double rounded = std::round(ratio);
  if (rounded < 1.0 || std::abs(ratio - rounded) > 1e-6 * rounded) {
    throw std::invalid_argument(
        "Simulator: the controller period must be a whole number of physics steps");
  }
  return static_cast<int>(rounded);
}

MotorLag make_motor(const VehicleModel& m) {
  const double hover = m.mass_kg() * m.gravity_mps2 / 4.0;
  return MotorLag(m.motor_time_constant_s, m.max_thrust_per_motor_n(), hover);
}

const VehicleModel& validated(const VehicleModel& m) {
  m.validate();
  return m;
}

}  // namespace

struct Simulator::Impl {
  VehicleModel model;
  Reference reference;
  Eigen::Vector3d mean_wind_world_mps;
  bool turbulence_on;
  int control_every;
  double disc_area_m2;
  Mixer mixer;
  std::array<MotorLag, 4> motors;
  GeometricController controller;
  RigidBody body;
  DrydenTurbulence turbulence;
  std::array<double, 4> command_n{};
  std::uint64_t steps = 0;
  double motors_power_w = 0.0;  // motors' share of state.power_w
  VehicleState state;

  Impl(const VehicleModel& m, const ControllerGains& gains, const WindModel& wind, Reference ref,
       std::uint64_t seed)
      : model(validated(m)),
        reference(std::move(ref)),
        mean_wind_world_mps(wind.mean_world_mps()),
        turbulence_on(wind.turbulence),
        control_every(controller_divider(m, gains)),
        disc_area_m2(kPi * m.rotor_radius_m * m.rotor_radius_m),
        mixer(m.arm_length_m(), m.yaw_moment_coefficient_m, m.max_thrust_per_motor_n()),
        motors{make_motor(m), make_motor(m), make_motor(m), make_motor(m)},
        controller(gains, m.mass_kg(), m.inertia_kgm2(), m.gravity_mps2),
        body(m.mass_kg(), m.inertia_kgm2(),
             Eigen::Vector3d(m.frame_side_m, m.frame_side_m, m.frame_height_m) / 2.0,
             m.gravity_mps2, reference.sample(0.0).p_world_m),
        turbulence(wind, derive_seed(seed, 0)) {
    for (int i = 0; i < 4; ++i) command_n[i] = motors[i].thrust_n();
    state.p_world_m = body.p_world_m();
    state.p_ref_world_m = state.p_world_m;
    state.wind_world_mps = mean_wind_world_mps;
    const Eigen::Vector3d v_rel_body = -mean_wind_world_mps;  // level at start
    update_power(v_rel_body);
  }

  double motor_power(double thrust_n, const Eigen::Vector3d& v_rel_body) const {
    double p = model.motor.power_w(thrust_n);
    if (model.inflow_model && thrust_n > 0.0) {
      const MomentumInflow in =
          momentum_inflow(thrust_n, disc_area_m2, model.air_density_kgpm3, v_rel_body.z(),
                          std::hypot(v_rel_body.x(), v_rel_body.y()));
      p = std::max(0.0, p - (in.ideal_hover_power_w - in.ideal_power_w) / model.inflow_efficiency);
    }
    return p;
  }

  // Fills thrusts and powers in state; returns the motors' total electrical power.
  double update_power(const Eigen::Vector3d& v_rel_body) {
    double motors_w = 0.0;
    for (int i = 0; i < 4; ++i) {
      state.motor_thrust_n[i] = motors[i].thrust_n();
      state.motor_power_w[i] = motor_power(state.motor_thrust_n[i], v_rel_body);
      motors_w += state.motor_power_w[i];
    }
    motors_power_w = motors_w;
    state.power_w = motors_w + model.payload_power_w + model.navigation_power_w;
    return motors_w;
  }

  void step() {
    if (state.battery_depleted) return;
    const double dt = model.physics_step_s;
    const double t0 = state.t_s;
    const Eigen::Matrix3d R = body.R_world_body();
    const Eigen::Vector3d v = state.v_world_mps;

    if (steps % static_cast<std::uint64_t>(control_every) == 0) {
      const ControlCommand cmd = controller.update(reference.sample(t0), state.p_world_m, v, R,
                                                   state.omega_body_radps, control_every * dt);
      command_n = mixer.mix(cmd.collective_n, cmd.torque_body_nm);
    }

    Eigen::Vector3d wind = mean_wind_world_mps;
    if (turbulence_on) {
      wind += turbulence.step(dt, state.p_world_m.z(), (v - mean_wind_world_mps).norm());
    }

    std::array<double, 4> mean_thrust{};
    for (int i = 0; i < 4; ++i) {
      motors[i].step(command_n[i], dt);
      mean_thrust[i] = motors[i].mean_thrust_n();
    }
    double collective = 0.0;
    Eigen::Vector3d torque_body;
    mixer.wrench(mean_thrust, collective, torque_body);

    const Eigen::Vector3d v_rel_world = v - wind;
    Eigen::Vector3d force_world =
        R.col(2) * collective + body_drag_n(v_rel_world, model.air_density_kgpm3,
                                            model.drag_coefficient, model.frame_area_m2);
    if (model.rotor_drag_coefficient_spm > 0.0) {
      force_world += R * rotor_drag_body_n(R.transpose() * v_rel_world, collective,
                                           model.rotor_drag_coefficient_spm);
    }
    body.step(dt, force_world, R * torque_body);

    ++steps;
    state.t_s = static_cast<double>(steps) * dt;  // no accumulated rounding
    state.p_world_m = body.p_world_m();
    state.v_world_mps = body.v_world_mps();
    state.q_world_body = body.q_world_body();
    state.omega_body_radps = body.omega_body_radps();
    state.wind_world_mps = wind;
    state.p_ref_world_m = reference.sample(state.t_s).p_world_m;

    const double p_prev = state.power_w;
    const double motors_prev = motors_power_w;
    const Eigen::Vector3d v_rel_body = state.q_world_body.conjugate() * (state.v_world_mps - wind);
    const double motors_now = update_power(v_rel_body);
    const double e_prev = state.energy_j;
    state.energy_j += 0.5 * (p_prev + state.power_w) * dt;
    state.motor_energy_j += 0.5 * (motors_prev + motors_now) * dt;

    const double battery = model.battery_energy_j;
    if (state.energy_j >= battery) {
      // Power is linear over the step, energy quadratic: solve E(tau) = battery in (0, dt].
      const double left = battery - e_prev;
      const double disc = p_prev * p_prev + 2.0 * (state.power_w - p_prev) * left / dt;
      const double tau = 2.0 * left / (p_prev + std::sqrt(std::max(disc, 0.0)));
      state.depletion_time_s = t0 + std::clamp(tau, 0.0, dt);
      state.battery_depleted = true;
      state.state_of_charge = 0.0;
    } else {
      state.state_of_charge = 1.0 - state.energy_j / battery;
    }
  }
};

Simulator::Simulator(const VehicleModel& model, const ControllerGains& gains, const WindModel& wind,
                     Reference reference, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(model, gains, wind, std::move(reference), seed)) {}

Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

void Simulator::step() {
  impl_->step();
}

void Simulator::run_until(double t_s) {
  const double half = 0.5 * impl_->model.physics_step_s;
  while (!impl_->state.battery_depleted && impl_->state.t_s < t_s - half) impl_->step();
}

const VehicleState& Simulator::state() const {
  return impl_->state;
}
const Reference& Simulator::reference() const {
  return impl_->reference;
}
const VehicleModel& Simulator::model() const {
  return impl_->model;
}

double Simulator::motor_power_w(double thrust_n, const Eigen::Vector3d& v_rel_body_mps) const {
  return impl_->motor_power(thrust_n, v_rel_body_mps);
}

}  // namespace skyrelay::physics
