#include "skyrelay/physics/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "skyrelay/common/units.hpp"
#include "skyrelay/physics/mixer.hpp"
#include "skyrelay/physics/rigid_body.hpp"
#include "skyrelay/physics/vehicle_file.hpp"

namespace skyrelay::physics {

const char* to_string(FlightOutcome o) {
  switch (o) {
    case FlightOutcome::flying:
      return "flying";
    case FlightOutcome::completed:
      return "completed";
    case FlightOutcome::battery_depleted:
      return "battery_depleted";
    case FlightOutcome::landed:
      return "landed";
    case FlightOutcome::crashed:
      return "crashed";
  }
  return "?";
}

const char* to_string(CrashCause c) {
  switch (c) {
    case CrashCause::none:
      return "none";
    case CrashCause::ground_impact:
      return "ground_impact";
    case CrashCause::unplanned_ground_contact:
      return "unplanned_ground_contact";
    case CrashCause::tilt:
      return "tilt";
    case CrashCause::non_finite:
      return "non_finite";
    case CrashCause::battery:
      return "battery";
  }
  return "?";
}

const char* to_string(FailsafeLevel l) {
  switch (l) {
    case FailsafeLevel::none:
      return "none";
    case FailsafeLevel::low:
      return "low";
    case FailsafeLevel::critical:
      return "critical";
    case FailsafeLevel::emergency:
      return "emergency";
  }
  return "?";
}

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

double hover_thrust_per_rotor_n(const VehicleModel& m) {
  return m.mass_kg() * m.gravity_mps2 / 4.0;
}

double nominal_bus_v(const BatteryModel& b) {
  return b.cells_series * b.ocv_per_cell_v(1.0);
}

// Yaw allocation of the mixer: reaction torque per newton of thrust at hover.
double yaw_coefficient_m(const VehicleModel& m) {
  if (m.power == PowerSource::table_fit) return m.yaw_moment_coefficient_m;
  const RotorOperatingPoint op =
      static_operating_point(m.rotorcraft, hover_thrust_per_rotor_n(m), m.air_density_kgpm3,
                             nominal_bus_v(m.rotorcraft.battery));
  return op.torque_nm / hover_thrust_per_rotor_n(m);
}

double max_thrust_per_rotor_n(const VehicleModel& m) {
  return max_collective_thrust_n(m) / 4.0;
}

// Rotor tables are pure functions of (rotor model, density, range) and take ~0.5 s to build, so
// flights of the same vehicle (a validation set, a sweep) share them. The memo is process-wide
// but holds only immutable values computed deterministically: results do not depend on it.
std::shared_ptr<const RotorTable> shared_rotor_table(const RotorModel& m, double rho,
                                                     double omega_min, double omega_max,
                                                     double axial, double edgewise) {
  std::ostringstream key;
  key.precision(17);
  const AirfoilPolar& a = m.airfoil;
  const BladeGeometry& b = m.blade;
  key << rho << ' ' << omega_min << ' ' << omega_max << ' ' << axial << ' ' << edgewise << ' '
      << m.radial_stations << ' ' << m.azimuth_stations << ' ' << m.tip_loss << m.swirl
      << m.rotational_augmentation << ' ' << m.air_kinematic_viscosity_m2ps << ' '
      << a.lift_slope_per_rad << ' ' << a.zero_lift_alpha_rad << ' ' << a.cl_max << ' ' << a.cl_min
      << ' ' << a.cd0 << ' ' << a.cd_lift_factor << ' ' << a.cl_min_drag << ' ' << a.reynolds_ref
      << ' ' << a.reynolds_exponent << ' ' << a.stall_blend_rad << ' ' << a.cd_max << ' '
      << b.radius_m << ' ' << b.blades << ' ' << b.hub_radius_over_R;
  for (std::size_t i = 0; i < b.r_over_R.size(); ++i) {
    key << ' ' << b.r_over_R[i] << ' ' << b.chord_over_R[i] << ' ' << b.pitch_rad[i];
  }
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const RotorTable>> cache;
  const std::string k = key.str();
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(k); it != cache.end()) return it->second;
  }
  auto table = std::make_shared<const RotorTable>(m, rho, omega_min, omega_max, axial, edgewise);
  const std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 32) cache.clear();  // bounded: a long sweep over many rotors
  return cache.emplace(k, std::move(table)).first->second;
}

bool finite(const Eigen::Vector3d& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

}  // namespace

std::shared_ptr<const RotorTable> flight_rotor_table(const VehicleModel& m) {
  if (m.power != PowerSource::bemt) return nullptr;
  const RotorcraftModel& rc = m.rotorcraft;
  // The table spans the speeds and inflows of flight (15 % to 110 % of the no-load speed at
  // the full pack's voltage, climbs and descents to 15 m/s, edgewise air to 30 m/s): a tight
  // range keeps the non-dimensional grid fine where it is used (1 % of the exact loads, rotor
  // tests). Anything outside falls back to the exact BEMT.
  const double omega_free = rc.motor.kv_rpm_per_v * kPi / 30.0 * nominal_bus_v(rc.battery);
  return shared_rotor_table(rc.rotor, m.air_density_kgpm3, 0.15 * omega_free, 1.1 * omega_free,
                            15.0, 30.0);
}

double hover_rotor_time_constant_s(const VehicleModel& m) {
  if (m.power == PowerSource::table_fit) return m.motor_time_constant_s;
  return static_operating_point(m.rotorcraft, hover_thrust_per_rotor_n(m), m.air_density_kgpm3,
                                nominal_bus_v(m.rotorcraft.battery))
      .time_constant_s;
}

double max_collective_thrust_n(const VehicleModel& m) {
  if (m.power == PowerSource::table_fit) return m.max_thrust_n;
  const BatteryModel& b = m.rotorcraft.battery;
  return 4.0 * max_static_thrust_n(m.rotorcraft, m.air_density_kgpm3,
                                   b.cells_series * b.cutoff_v_per_cell);
}

struct Simulator::Impl {
  VehicleModel model;
  bool bemt;
  Reference reference;
  double reference_start_s = 0.0;    // simulator time of the reference's t = 0
  ReferenceSample reference_sample;  // reference_at's last answer, at reference_sample_t_s
  double reference_sample_t_s = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d mean_wind_world_mps;
  bool turbulence_on;
  double cos_crash_tilt;  // the body's z axis below this z component: tilted past the limit
  int control_every;
  Mixer mixer;
  std::array<MotorLag, 4> motors;  // table_fit
  GeometricController controller;
  RigidBody body;
  DrydenTurbulence turbulence;
  std::array<double, 4> command_n{};
  std::uint64_t steps = 0;
  double motors_power_w = 0.0;  // motors' share of state.power_w
  double external_power_w = 0.0;
  VehicleState state;

  // bemt
  std::shared_ptr<const RotorTable> table;
  BldcConstants motor_constants;           // of model.rotorcraft.motor
  BatteryStepConstants battery_constants;  // of model.rotorcraft.battery and the step
  std::array<BldcState, 4> rotor{};
  std::array<RotorLoads, 4> loads{};
  std::array<Eigen::Vector3d, 4> rotor_position_body_m{};  // hubs, body frame
  std::array<Eigen::Vector3d, 4> v_hub_body{};             // hub air velocity of this step
  std::array<double, 4> v_hub_edgewise_mps{};              // its in-plane magnitude
  double hover_thrust_n = 0.0;                             // per rotor, m g / 4
  BatteryState battery;
  double static_thrust_per_omega2 = 0.0;  // hover T / omega^2, to start the thrust -> speed map

  Impl(const VehicleModel& m, const ControllerGains& gains, const WindModel& wind, Reference ref,
       std::uint64_t seed)
      : model(validated(m)),
        bemt(m.power == PowerSource::bemt),
        reference(std::move(ref)),
        mean_wind_world_mps(wind.mean_world_mps()),
        turbulence_on(wind.turbulence),
        cos_crash_tilt(std::cos(std::min(m.crash_tilt_rad, std::numbers::pi))),
        control_every(controller_divider(m, gains)),
        mixer(m.arm_length_m(), yaw_coefficient_m(m), max_thrust_per_rotor_n(m)),
        motors{make_motor(m), make_motor(m), make_motor(m), make_motor(m)},
        controller(gains, m.mass_kg(), m.inertia_kgm2(), m.gravity_mps2),
        body(m.mass_kg(), m.inertia_kgm2(),
             Eigen::Vector3d(m.frame_side_m, m.frame_side_m, m.frame_height_m) / 2.0,
             m.gravity_mps2, reference.sample(0.0).p_world_m),
        turbulence(wind, derive_seed(seed, 0)),
        motor_constants(model.rotorcraft.motor),
        battery_constants(battery_step_constants(model.rotorcraft.battery, model.physics_step_s)) {
    body.add_ground(model.ground_height_m);
    controller.set_max_collective_n(max_collective_thrust_n(model));
    state.p_world_m = body.p_world_m();
    state.p_ref_world_m = state.p_world_m;
    state.wind_world_mps = mean_wind_world_mps;
    const Eigen::Vector3d v_rel_body = -mean_wind_world_mps;  // level at start
    if (bemt) {
      init_bemt(v_rel_body);
    } else {
      for (int i = 0; i < 4; ++i) command_n[i] = motors[i].thrust_n();
      update_power(v_rel_body);
    }
  }

  void init_bemt(const Eigen::Vector3d& v_rel_body) {
    const RotorcraftModel& rc = model.rotorcraft;
    hover_thrust_n = hover_thrust_per_rotor_n(model);
    for (int i = 0; i < 4; ++i) rotor_position_body_m[i] = mixer.rotor_position_body_m(i);
    const double hover_t = hover_thrust_n;
    const double v_nom = nominal_bus_v(rc.battery);
    const RotorOperatingPoint op =
        static_operating_point(rc, hover_t, model.air_density_kgpm3, v_nom);
    table = flight_rotor_table(model);
    static_thrust_per_omega2 = hover_t / (op.omega_radps * op.omega_radps);
    battery = battery_initial_state(rc.battery, 1.0);
    for (int i = 0; i < 4; ++i) {
      rotor[i].omega_radps = op.omega_radps;
      command_n[i] = hover_t;
    }
    evaluate_rotors(v_rel_body, Eigen::Vector3d::Zero());
    double motors_w = 0.0;
    for (int i = 0; i < 4; ++i) {
      // Steady state at the start: the motor already holds its speed.
      const double duty = bldc_feedforward_duty(rc.motor, rotor[i].omega_radps, loads[i].torque_nm,
                                                battery.voltage_v);
      rotor[i].duty = duty;
      const double k = rc.motor.torque_constant_nm_per_a();
      rotor[i].current_a = loads[i].torque_nm / k + rc.motor.no_load_current_a;
      rotor[i].shaft_torque_nm = loads[i].torque_nm;
      rotor[i].electrical_power_w =
          duty * battery.voltage_v * rotor[i].current_a / rc.motor.esc_efficiency;
      rotor[i].mean_electrical_power_w = rotor[i].electrical_power_w;
      motors_w += rotor[i].electrical_power_w;
    }
    battery.voltage_v = battery_loaded_voltage_v(
        rc.battery, battery, motors_w + model.payload_power_w + model.navigation_power_w);
    battery.filtered_voltage_v = battery.voltage_v;  // already hovering: the monitor settled
    fill_bemt_state();
  }

  // BEMT loads of every rotor at its current speed, from the air velocity at its hub
  // (v_hub_body, kept for the direction of the H-force).
  void evaluate_rotors(const Eigen::Vector3d& v_rel_body, const Eigen::Vector3d& omega_body) {
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d& v_hub = v_hub_body[i] =
          v_rel_body + omega_body.cross(rotor_position_body_m[i]);
      // sqrt, not hypot: air speeds cannot overflow, and hypot's care costs a tenth of a step.
      v_hub_edgewise_mps[i] = std::sqrt(v_hub.x() * v_hub.x() + v_hub.y() * v_hub.y());
      loads[i] = table->loads(rotor[i].omega_radps, v_hub.z(), v_hub_edgewise_mps[i]);
    }
  }

  void fill_bemt_state() {
    double shaft = 0.0, motors_w = 0.0;
    for (int i = 0; i < 4; ++i) {
      state.motor_thrust_n[i] = loads[i].thrust_n;
      state.motor_power_w[i] = rotor[i].mean_electrical_power_w;
      state.rotor_speed_radps[i] = rotor[i].omega_radps;
      shaft += loads[i].shaft_power_w;
      motors_w += rotor[i].mean_electrical_power_w;
    }
    motors_power_w = motors_w;
    state.shaft_power_w = shaft;
    state.power_w = motors_w + model.payload_power_w + model.navigation_power_w + external_power_w;
    state.battery_voltage_v = battery.voltage_v;
    state.battery_filtered_voltage_v = battery.filtered_voltage_v;
    state.battery_current_a = battery.current_a;
  }

  // table_fit: fills thrusts and powers in state; returns the motors' total electrical power.
  double update_power(const Eigen::Vector3d& v_rel_body) {
    double motors_w = 0.0;
    for (int i = 0; i < 4; ++i) {
      state.motor_thrust_n[i] = motors[i].thrust_n();
      state.motor_power_w[i] = table_fit_motor_power_w(model, state.motor_thrust_n[i], v_rel_body);
      motors_w += state.motor_power_w[i];
    }
    motors_power_w = motors_w;
    state.power_w = motors_w + model.payload_power_w + model.navigation_power_w + external_power_w;
    return motors_w;
  }

  void end(FlightOutcome o, double t, CrashCause c = CrashCause::none) {
    state.outcome = o;
    state.crash_cause = c;
    state.outcome_time_s = t;
    if (o == FlightOutcome::battery_depleted && !state.battery_depleted) {
      state.battery_depleted = true;
      state.depletion_time_s = t;
    }
  }

  // The pack is cut off at time t: on the ground the flight ends, in the air the motors stop.
  void cut_off(double t) {
    state.battery_depleted = true;
    state.depletion_time_s = t;
    if (body.ground_contact()) {
      end(FlightOutcome::battery_depleted, t);
      return;
    }
    state.motors_off = true;
    for (int i = 0; i < 4; ++i) {
      state.motor_thrust_n[i] = 0.0;
      state.motor_power_w[i] = 0.0;
      state.rotor_speed_radps[i] = 0.0;
      rotor[i] = BldcState{};
    }
    motors_power_w = 0.0;
    state.power_w = 0.0;
    state.shaft_power_w = 0.0;
    state.battery_current_a = 0.0;
  }

  // Battery failsafe: levels reached by the state of charge, and the action.
  void check_failsafe() {
    const FailsafeModel& f = model.failsafe;
    // The charge counted (PX4 with BAT_CAPACITY set counts coulombs): a voltage-based estimate
    // without sag compensation reads a high-C pack far too low, and with it far too high near
    // empty (the LiPo curve is flat in the middle), so neither is taken.
    const double soc = state.state_of_charge;
    state.failsafe_soc = soc;
    const double t = state.t_s;
    FailsafeLevel level = FailsafeLevel::none;
    if (soc <= f.emergency_soc) {
      level = FailsafeLevel::emergency;
    } else if (soc <= f.critical_soc) {
      level = FailsafeLevel::critical;
    } else if (soc <= f.low_soc) {
      level = FailsafeLevel::low;
    }
    if (level <= state.failsafe_level) return;
    // Record every level passed, also several in one step.
    if (level >= FailsafeLevel::low && state.failsafe_low_s < 0.0) state.failsafe_low_s = t;
    if (level >= FailsafeLevel::critical && state.failsafe_critical_s < 0.0) {
      state.failsafe_critical_s = t;
    }
    if (level >= FailsafeLevel::emergency && state.failsafe_emergency_s < 0.0) {
      state.failsafe_emergency_s = t;
    }
    const FailsafeLevel before = state.failsafe_level;
    state.failsafe_level = level;
    if (f.action == BatteryFailsafe::none || state.motors_off) return;
    if (level >= FailsafeLevel::critical && before < FailsafeLevel::critical) {
      fly_failsafe(false);
    } else if (level == FailsafeLevel::low && f.action == BatteryFailsafe::return_home) {
      fly_failsafe(true);
    }
  }

  // Replaces the reference by a return to home (to_home) or a landing where the vehicle is,
  // from the commanded state, one waypoint per second at the failsafe's speeds.
  void fly_failsafe(bool to_home) {
    const FailsafeModel& f = model.failsafe;
    const double t = state.t_s;
    const ReferenceSample start = reference_at(t);
    const double ground_z = model.ground_height_m + 0.5 * model.frame_height_m;
    std::vector<Eigen::Vector3d> w;
    Eigen::Vector3d p = start.p_world_m;
    if (to_home) {
      const Eigen::Vector3d home(f.home_world_m.x(), f.home_world_m.y(), p.z());
      const double d = (home - p).norm();
      const int n = std::max(1, static_cast<int>(std::ceil(d / f.return_speed_mps)));
      for (int i = 1; i <= n; ++i) w.push_back(p + (home - p) * (static_cast<double>(i) / n));
      p = home;
    }
    const double h = std::max(0.0, p.z() - ground_z);
    const int n = std::max(1, static_cast<int>(std::ceil(h / f.descent_speed_mps)));
    for (int i = 1; i <= n; ++i) {
      w.emplace_back(p.x(), p.y(), p.z() - h * static_cast<double>(i) / n);
    }
    // A gentle limit: the controller must follow it with a sagging pack.
    set_reference(Reference::from_state(start, std::move(w), 1.0, 1.0), t);
    state.failsafe_active = true;
  }

  bool ended() const { return state.outcome != FlightOutcome::flying; }

  // The reference at simulator time t. A step samples it at its end (p_ref, for the log and the
  // ground check) and the next step's controller at the same time: the second is the first.
  const ReferenceSample& reference_at(double t_s) {
    if (t_s != reference_sample_t_s) {
      reference_sample = reference.sample(t_s - reference_start_s);
      reference_sample_t_s = t_s;
    }
    return reference_sample;
  }
  void set_reference(Reference r, double start_s) {
    reference = std::move(r);
    reference_start_s = start_s;
    reference_sample_t_s = std::numeric_limits<double>::quiet_NaN();  // never equal: resample
  }

  void step() {
    if (ended()) return;
    const double dt = model.physics_step_s;
    const double t0 = state.t_s;
    const Eigen::Matrix3d R = body.R_world_body();
    const Eigen::Vector3d v = state.v_world_mps;

    if (steps % static_cast<std::uint64_t>(control_every) == 0 && !state.motors_off) {
      const ControlCommand cmd = controller.update(reference_at(t0), state.p_world_m, v, R,
                                                   state.omega_body_radps, control_every * dt);
      command_n = mixer.mix(cmd.collective_n, cmd.torque_body_nm);
    }

    Eigen::Vector3d wind = mean_wind_world_mps;
    if (turbulence_on) {
      wind += turbulence.step(dt, state.p_world_m.z(), (v - mean_wind_world_mps).norm());
    }
    const Eigen::Vector3d v_rel_world = v - wind;

    Eigen::Vector3d force_world = drag_world_n(model, R, v_rel_world);
    Eigen::Vector3d torque_body = Eigen::Vector3d::Zero();
    if (state.motors_off) {
      // Stopped rotors: no thrust, no power; the body and its drag fall.
    } else if (bemt) {
      step_rotors(R, v_rel_world, dt, force_world, torque_body);
    } else {
      std::array<double, 4> mean_thrust{};
      for (int i = 0; i < 4; ++i) {
        motors[i].step(command_n[i], dt);
        mean_thrust[i] = motors[i].mean_thrust_n();
      }
      double collective = 0.0;
      mixer.wrench(mean_thrust, collective, torque_body);
      force_world += R.col(2) * collective;
      if (model.rotor_drag_coefficient_spm > 0.0) {
        force_world += R * rotor_drag_body_n(R.transpose() * v_rel_world, collective,
                                             model.rotor_drag_coefficient_spm);
      }
    }
    body.step(dt, force_world, R * torque_body);

    ++steps;
    state.t_s = static_cast<double>(steps) * dt;  // no accumulated rounding
    state.p_world_m = body.p_world_m();
    state.v_world_mps = body.v_world_mps();
    state.q_world_body = body.q_world_body();
    state.omega_body_radps = body.omega_body_radps();
    state.wind_world_mps = wind;
    state.p_ref_world_m = reference_at(state.t_s).p_world_m;

    if (state.motors_off) {
      // Nothing draws from a cut-off pack.
    } else if (bemt) {
      // The load of this step was set before it (power held over the step): rectangle rule.
      const double payload_w = model.payload_power_w + model.navigation_power_w + external_power_w;
      double motors_w = 0.0;
      for (const BldcState& r : rotor) motors_w += r.mean_electrical_power_w;
      battery_step(model.rotorcraft.battery, battery, motors_w + payload_w, battery_constants);
      state.energy_j = battery.energy_drawn_j;
      state.motor_energy_j += motors_w * dt;
      state.payload_energy_j += payload_w * dt;
      state.state_of_charge = battery.soc;
      fill_bemt_state();
      if (battery.at_cutoff) cut_off(state.t_s);
    } else {
      // Nothing above changed the power or energy of the previous step: trapezoidal energy.
      const double p_prev = state.power_w;
      const double motors_prev = motors_power_w;
      const double e_prev = state.energy_j;
      const Eigen::Vector3d v_rel_body =
          state.q_world_body.conjugate() * (state.v_world_mps - wind);
      const double motors_now = update_power(v_rel_body);
      state.energy_j += 0.5 * (p_prev + state.power_w) * dt;
      state.motor_energy_j += 0.5 * (motors_prev + motors_now) * dt;
      state.payload_energy_j = state.energy_j - state.motor_energy_j;
      const double battery_j = model.battery_energy_j;
      if (state.energy_j >= battery_j) {
        // Power is linear over the step, energy quadratic: solve E(tau) = battery in (0, dt].
        const double left = battery_j - e_prev;
        const double disc = p_prev * p_prev + 2.0 * (state.power_w - p_prev) * left / dt;
        const double tau = 2.0 * left / (p_prev + std::sqrt(std::max(disc, 0.0)));
        state.state_of_charge = 0.0;
        cut_off(t0 + std::clamp(tau, 0.0, dt));
      } else {
        state.state_of_charge = 1.0 - state.energy_j / battery_j;
      }
    }
    check_crash(v);
    if (!ended()) check_failsafe();
  }

  void step_rotors(const Eigen::Matrix3d& R, const Eigen::Vector3d& v_rel_world, double dt,
                   Eigen::Vector3d& force_world, Eigen::Vector3d& torque_body) {
    const Eigen::Vector3d v_rel_body = R.transpose() * v_rel_world;
    evaluate_rotors(v_rel_body, state.omega_body_radps);
    Eigen::Vector3d f_body = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d& r_i = rotor_position_body_m[i];
      const Eigen::Vector3d& v_hub = v_hub_body[i];
      Eigen::Vector3d f_i(0.0, 0.0, loads[i].thrust_n);
      const double vx = v_hub_edgewise_mps[i];
      if (vx > 1e-9) {  // H-force opposes the hub's in-plane motion through the air
        const double h_per_speed = loads[i].h_force_n / vx;
        f_i.x() -= h_per_speed * v_hub.x();
        f_i.y() -= h_per_speed * v_hub.y();
      }
      f_body += f_i;
      torque_body += r_i.cross(f_i);
      // The thrust that the command asks for, at this rotor's present inflow: thrust scales as
      // omega^2 at fixed advance ratios, so the needed speed is omega sqrt(T_cmd / T).
      // The ESC's feed-forward estimates the torque at the commanded speed (Q ~ omega^2, so
      // Q (omega_cmd / omega)^2 = Q T_cmd / T); the rotor is loaded by the present torque and
      // its slope 2 Q / omega over the step.
      const double t_now = loads[i].thrust_n;
      const double t_cmd = std::max(command_n[i], 0.0);
      const double q_now = loads[i].torque_nm;
      const double inv_w = 1.0 / std::max(rotor[i].omega_radps, 1e-6);
      double omega_cmd = 0.0, q_feedforward = 0.0;
      if (t_now > 1e-3 * hover_thrust_n) {
        const double thrust_ratio = t_cmd / t_now;
        omega_cmd = rotor[i].omega_radps * std::sqrt(thrust_ratio);
        q_feedforward = q_now * thrust_ratio;
      } else {
        omega_cmd = std::sqrt(t_cmd / static_thrust_per_omega2);
        const double speed_ratio = omega_cmd * inv_w;
        q_feedforward = q_now * speed_ratio * speed_ratio;
      }
      BldcLoad load;
      load.q_load_nm = q_now;
      load.q_feedforward_nm = q_feedforward;
      load.dq_load_domega_nm_s = std::max(0.0, 2.0 * q_now * inv_w);
      bldc_step_with_load(motor_constants, rotor[i], omega_cmd, load, battery.voltage_v, dt);
      // The motor's shaft torque reacts on the frame, about the spin axis.
      torque_body.z() += mixer.reaction_sign(i) * rotor[i].shaft_torque_nm;
    }
    force_world += R * f_body;
  }

  void check_crash(const Eigen::Vector3d& v_before) {
    if (state.motors_off) {
      check_fall(v_before);
      return;
    }
    const bool ok = finite(state.p_world_m) && finite(state.v_world_mps) &&
                    finite(state.omega_body_radps) && std::isfinite(state.q_world_body.w()) &&
                    std::isfinite(state.energy_j) && std::isfinite(state.power_w);
    if (!ok) {
      end(FlightOutcome::crashed, state.t_s, CrashCause::non_finite);
      return;
    }
    // The body's z axis in the world, z component: 1 - 2 (x^2 + y^2) of the unit quaternion.
    const Eigen::Quaterniond& q = state.q_world_body;
    const double b3_z = 1.0 - 2.0 * (q.x() * q.x() + q.y() * q.y());
    if (b3_z < cos_crash_tilt) {  // tilt = acos(b3_z) > crash_tilt_rad
      end(FlightOutcome::crashed, state.t_s, CrashCause::tilt);
      return;
    }
    state.ground_contact = body.ground_contact();
    if (!state.ground_contact) return;
    if (v_before.norm() > model.landing_speed_mps) {
      end(FlightOutcome::crashed, state.t_s, CrashCause::ground_impact);
    } else if (state.p_ref_world_m.z() > model.ground_height_m + model.frame_height_m + 1.0) {
      end(FlightOutcome::crashed, state.t_s, CrashCause::unplanned_ground_contact);
    } else if (state.failsafe_active && state.t_s >= reference_start_s + reference.duration_s()) {
      end(FlightOutcome::landed, state.t_s);
    }
  }

  // The motors stopped in the air: the fall ends on the ground, a crash unless it is slow.
  void check_fall(const Eigen::Vector3d& v_before) {
    const Eigen::Quaterniond& q = state.q_world_body;
    const double b3_z = 1.0 - 2.0 * (q.x() * q.x() + q.y() * q.y());
    const bool ok = finite(state.p_world_m) && finite(state.v_world_mps);
    state.ground_contact = body.ground_contact();
    if (!ok || b3_z < cos_crash_tilt ||
        (state.ground_contact && v_before.norm() > model.landing_speed_mps)) {
      end(FlightOutcome::crashed, state.t_s, CrashCause::battery);
    } else if (state.ground_contact) {
      end(FlightOutcome::battery_depleted, state.t_s);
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
  while (!impl_->ended() && impl_->state.t_s < t_s - half) impl_->step();
}

void Simulator::set_external_power_w(double p_w) {
  impl_->external_power_w = std::isfinite(p_w) ? std::max(p_w, 0.0) : 0.0;
}

void Simulator::complete() {
  Impl& m = *impl_;
  if (m.state.failsafe_active || m.state.motors_off) {
    // Never completed in the air: fly the failsafe (or the fall) to its end.
    const double limit = m.state.t_s + 600.0;
    while (!m.ended() && m.state.t_s < limit) m.step();
  }
  if (!m.ended()) m.end(FlightOutcome::completed, m.state.t_s);
}

double Simulator::failsafe_until_s() const {
  const Impl& m = *impl_;
  if (m.ended()) return -std::numeric_limits<double>::infinity();
  if (m.state.motors_off) return m.state.t_s + 60.0;
  if (m.state.failsafe_active) return m.reference_start_s + m.reference.duration_s() + 10.0;
  return -std::numeric_limits<double>::infinity();
}

const VehicleState& Simulator::state() const {
  return impl_->state;
}
void Simulator::set_reference(Reference reference, double start_s) {
  if (impl_->state.failsafe_active) return;  // the failsafe flies the vehicle now
  impl_->set_reference(std::move(reference), start_s);
}

double Simulator::reference_start_s() const {
  return impl_->reference_start_s;
}

const Reference& Simulator::reference() const {
  return impl_->reference;
}
const VehicleModel& Simulator::model() const {
  return impl_->model;
}

double Simulator::motor_power_w(double thrust_n, const Eigen::Vector3d& v_rel_body_mps) const {
  return table_fit_motor_power_w(impl_->model, thrust_n, v_rel_body_mps);
}

}  // namespace skyrelay::physics
