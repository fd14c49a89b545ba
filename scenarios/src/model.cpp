#include "skyrelay/scenarios/model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "skyrelay/common/units.hpp"
#include "skyrelay/physics/simulator.hpp"
#include "skyrelay/physics/trim.hpp"
#include "skyrelay/scenarios/physics_model.hpp"

namespace skyrelay::scenarios {

namespace {
/// Above any payload.elements or payload.antennas the schema admits.
constexpr double kMaxPayloadCount = 1e9;
}  // namespace

radio::LinkModel link_model(const Scenario& s) {
  radio::LinkModel m;
  m.payload = s.payload.type == PayloadType::ris ? radio::Payload::ris : radio::Payload::fdr;
  m.params.bandwidth_hz = s.radio.bandwidth_hz;
  m.params.noise_power_w = dbm_to_w(s.radio.noise_power_dbm);
  m.params.gn_tx_power_w = dbm_to_w(s.radio.gn_tx_power_dbm);
  m.params.snr_threshold = db_to_linear(s.radio.snr_threshold_db);
  m.params.wavelength_m = s.radio.wavelength_m;
  m.params.reference_distance_m = s.radio.reference_distance_m;
  m.params.path_loss_exponent = s.radio.path_loss_exponent;
  m.params.gain_tx = db_to_linear(s.radio.gn_antenna_gain_db);
  m.params.gain_rx = db_to_linear(s.radio.bs_antenna_gain_db);
  m.ris.elements = s.payload.elements;
  // A_t = A_r = A_n / 2 (Sec. IV); an odd count gives the extra antenna to reception.
  m.fdr.antennas_tx = s.payload.antennas / 2;
  m.fdr.antennas_rx = s.payload.antennas - m.fdr.antennas_tx;
  m.fdr.relay_max_power_w = dbm_to_w(s.payload.relay_max_power_dbm);
  m.fdr.sic = db_to_linear(s.payload.sic_db);
  return m;
}

int ris_rows(const Scenario& s) {
  const int m = std::max(1, s.payload.elements);
  if (s.radio.ris.rows > 0) return s.radio.ris.rows;
  int rows = 1;
  for (int r = 1; static_cast<long>(r) * r <= m; ++r) {
    if (m % r == 0) rows = r;
  }
  return rows;
}

radio::OrientedModel oriented_model(const Scenario& s) {
  radio::OrientedModel m;
  m.attitude_aware = s.radio.attitude_aware;
  m.channel = s.radio.channel;
  const double deg = kPi / 180.0;
  m.ris.rows = ris_rows(s);
  m.ris.columns = std::max(1, s.payload.elements) / m.ris.rows;
  m.ris.spacing_m = s.radio.ris.spacing_m;
  m.ris.pattern_q = s.radio.ris.pattern_q;
  m.ris.element_gain = db_to_linear(s.radio.ris.element_gain_db);
  const Eigen::Vector3d& rpy = s.radio.ris.mount_rpy_deg;
  m.ris.R_body_panel = radio::rotation_rpy(rpy.x() * deg, rpy.y() * deg, rpy.z() * deg);
  m.ris.phase_tracking = s.radio.ris.phase_tracking;
  m.fdr.pattern = s.radio.fdr.pattern;
  m.fdr.pattern_q = s.radio.fdr.pattern_q;
  m.fdr.boresight_body = s.radio.fdr.boresight_body.normalized();
  m.a2g.environment = s.radio.a2g.environment;
  m.a2g.rician_k = db_to_linear(s.radio.a2g.rician_k_db);
  return m;
}

double payload_weight_kg(const Scenario& s) {
  return s.payload.type == PayloadType::ris
             ? s.payload.elements * s.payload.element_weight_kg   // R_w,RIS = M E_w
             : s.payload.antennas * s.payload.antenna_weight_kg;  // R_w,DF = A_n A_w
}

planner::ZengParams zeng_params(const Scenario& s) {
  planner::ZengParams z;  // Table I of Zeng et al. for the rotor
  z.weight_n = (s.uav.mass_kg + payload_weight_kg(s)) * s.environment.gravity_mps2;
  z.air_density_kgpm3 = s.environment.air_density_kgpm3;
  return z;
}

planner::SteadyPowerTable steady_power_table(const Scenario& s) {
  const physics::VehicleModel vm = vehicle_model(s);
  const std::shared_ptr<const physics::RotorTable> rotor = physics::flight_rotor_table(vm);
  planner::SteadyPowerTable t;
  t.speed_step_mps = 1.0;
  // Airspeeds up to v_max plus the mean wind and a margin for the SCA's trial steps.
  t.speeds =
      static_cast<int>(std::ceil(kmh_to_mps(s.uav.max_speed_kmh) + s.environment.wind_speed_mps)) +
      5;
  t.load_min = 0.5;
  t.load_step = 0.125;
  t.loads = 13;  // n in [0.5, 2]
  std::vector<double> speeds, loads;
  for (int i = 0; i < t.speeds; ++i) speeds.push_back(i * t.speed_step_mps);
  for (int j = 0; j < t.loads; ++j) loads.push_back(t.load_min + j * t.load_step);
  t.power_w = physics::steady_flight_power_table_w(vm, speeds, loads, rotor.get());
  return t;
}

planner::PowerParams nominal_power_params(const Scenario& s) {
  planner::PowerParams p;
  p.motor = s.uav.motor;
  p.frame_weight_kg = s.uav.mass_kg;
  p.max_thrust_kg = s.uav.max_thrust_kg;
  p.max_speed_mps = kmh_to_mps(s.uav.max_speed_kmh);
  p.max_accel_mps2 = std::isinf(s.uav.max_accel_mps2) ? 1e300 : s.uav.max_accel_mps2;
  p.air_density_kgpm3 = s.environment.air_density_kgpm3;
  p.wind_speed_mps = s.environment.wind_speed_mps;
  p.drag_coefficient = s.uav.drag_coefficient;
  p.frame_area_m2 = s.uav.frame_area_m2;
  p.gravity_mps2 = s.environment.gravity_mps2;
  p.navigation_power_w = s.uav.navigation_power_w;
  p.battery_j = wh_to_j(s.uav.battery_wh);
  p.slot_s = s.planner.slot_s;
  p.wind_direction_rad = s.environment.wind_direction_deg * kPi / 180.0;
  p.model = s.planner.power_model;
  p.zeng = zeng_params(s);
  p.payload_weight_kg = payload_weight_kg(s);
  if (s.payload.type == PayloadType::ris) {
    p.payload_fixed_power_w =
        s.payload.elements * s.payload.element_power_w + s.payload.controller_power_w;  // eq. (15)
    p.relay_power_factor = 0.0;
  } else {
    p.payload_fixed_power_w = s.payload.antennas * s.payload.transceiver_power_w;  // eq. (16)
    p.relay_power_factor = 1.0 + s.payload.pa_inverse_efficiency;
  }
  p.battery_nominal_j = p.battery_j;
  return p;
}

planner::PowerParams power_params(const Scenario& s) {
  planner::PowerParams p = nominal_power_params(s);
  double usable_j = p.battery_j;
  if (p.model == planner::PowerModelKind::physics) {
    p.steady = steady_power_table(s);
    // The pack delivers less than its nominal energy before the cut-off: R_0, R_1 losses and
    // the charge below the cut-off voltage, more under a heavier load. Priced at the hover
    // load with the relay at full power, the plan's typical draw.
    const double relay_w =
        s.payload.type == PayloadType::fdr ? dbm_to_w(s.payload.relay_max_power_dbm) : 0.0;
    const double hover_w = planner::slot_power_w(p, 0.0, relay_w);
    usable_j =
        std::min(p.battery_j, physics::usable_battery_energy_j(vehicle_model(s), hover_w, 0.1));
  }
  p.battery_j = usable_j * (1.0 - s.planner.energy_reserve_fraction);
  // The climb from the pad and the descent to it come out of the same pack: the plan gets
  // what is left of its budget after them.
  if (s.mission.takeoff_landing) p.battery_j = std::max(0.0, p.battery_j - takeoff_landing_energy_j(s, p));
  return p;
}

double takeoff_landing_energy_j(const Scenario& s, const planner::PowerParams& p) {
  if (!s.mission.takeoff_landing) return 0.0;
  // The flight's climb (cosim's physics waypoints): from the pad at ground level to the
  // altitude at climb_speed_mps, one waypoint per slot, then a one-slot hop to the start; the
  // descent reverses it.
  const double climb_m = s.uav.altitude_m - 0.5 * s.physics.frame_height_m;
  const double step_m = s.mission.climb_speed_mps * s.planner.slot_s;
  const int moves = std::max(1, static_cast<int>(std::ceil(climb_m / step_m)));
  const double v_mps = climb_m / (moves * s.planner.slot_s);
  const double relay_w =
      s.payload.type == PayloadType::fdr ? dbm_to_w(s.payload.relay_max_power_dbm) : 0.0;
  // A slot at the vertical speed priced as flight at that airspeed, plus, climbing, the rate of
  // work against gravity m g v (a lower bound of what lifting costs); descending gets no credit
  // for it. The hop prices as a hover slot each way.
  const double mass_kg = p.frame_weight_kg + p.payload_weight_kg;
  const double moving_w = planner::slot_power_w(p, v_mps, relay_w);
  const double climb_w = moving_w + mass_kg * p.gravity_mps2 * v_mps;
  const double hover_w = planner::slot_power_w(p, 0.0, relay_w);
  return (moves * (climb_w + moving_w) + 2.0 * hover_w) * s.planner.slot_s;
}

void check_power_model_covers_flight(const Scenario& s) {
  if (s.physics.engine != Engine::bullet || s.physics.power != PowerSource::bemt ||
      s.planner.power_model == planner::PowerModelKind::physics) {
    return;
  }
  const planner::PowerParams model = power_params(s);
  Scenario truth_s = s;
  truth_s.planner.power_model = planner::PowerModelKind::physics;
  const planner::PowerParams truth = power_params(truth_s);
  const double relay_w =
      s.payload.type == PayloadType::fdr ? dbm_to_w(s.payload.relay_max_power_dbm) : 0.0;
  // The dearest speed relative to the model: a plan that spends the model's budget flying
  // there draws the most from the pack.
  double worst = 0.0, worst_v = 0.0, model_w = 0.0, truth_w = 0.0;
  for (double v = 0.0; v <= model.max_speed_mps + 1e-9; v += 0.5) {
    const double m = planner::slot_power_w(model, v, relay_w);
    const double t = planner::slot_power_w(truth, v, relay_w);
    if (t / m > worst) worst = t / m, worst_v = v, model_w = m, truth_w = t;
  }
  const double usable_j = truth.battery_j / (1.0 - s.planner.energy_reserve_fraction);
  if (worst * model.battery_j <= usable_j) return;
  std::ostringstream msg;
  msg.precision(4);
  msg << "planner.power_model: " << name_of(planner::kPowerModelNames, s.planner.power_model)
      << " prices flight at " << worst_v << " m/s at " << model_w << " W, but vehicle "
      << vehicle_name(s) << " draws " << truth_w << " W there (physics.power: bemt): a plan that "
      << "spends its budget of " << model.battery_j / 1e3 << " kJ would draw up to "
      << worst * model.battery_j / 1e3 << " kJ from a pack that delivers " << usable_j / 1e3
      << " kJ before its cut-off; use planner.power_model: physics, or raise "
         "planner.energy_reserve_fraction to at least "
      << std::min(0.9,
                  std::ceil(100.0 * (1.0 - usable_j / (worst * model.battery_nominal_j))) / 100.0);
  throw ScenarioError(msg.str());
}

std::vector<Eigen::Vector3d> gn_positions_world_m(const Scenario& s) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(s.ground_nodes.positions_m.size());
  for (const auto& xy : s.ground_nodes.positions_m) {
    out.emplace_back(xy.x(), xy.y(), s.ground_nodes.height_m);
  }
  return out;
}

planner::Problem planner_problem(const Scenario& s) {
  planner::Problem pr;
  pr.gn_world_m = gn_positions_world_m(s);
  pr.bs_world_m = s.base_station.position_m;
  pr.altitude_m = s.uav.altitude_m;
  pr.area_side_m = s.area.side_m;
  pr.link = link_model(s);
  pr.power = power_params(s);
  pr.oriented = oriented_model(s);
  if (s.planner.attitude_aware) {
    // The drag the flight will see: the vehicle file's frame drag area along body x (bemt),
    // or C_d A_UAV (table_fit); both in the mean wind of the scenario.
    pr.tilt.enabled = true;
    pr.tilt.mass_kg = s.uav.mass_kg + payload_weight_kg(s);
    pr.tilt.drag_area_m2 = s.physics.power == PowerSource::bemt
                               ? vehicle_model(s).rotorcraft.drag_area_body_m2.x()
                               : s.uav.drag_coefficient * s.uav.frame_area_m2;
    pr.tilt.air_density_kgpm3 = s.environment.air_density_kgpm3;
    pr.tilt.gravity_mps2 = s.environment.gravity_mps2;
    const double dir = s.environment.wind_direction_deg * kPi / 180.0;
    pr.tilt.wind_world_mps =
        s.environment.wind_speed_mps * Eigen::Vector3d(std::cos(dir), std::sin(dir), 0.0);
  }
  return pr;
}

planner::PlannerOptions planner_options(const Scenario& s) {
  planner::PlannerOptions o;
  o.algorithm = s.planner.algorithm;
  o.schedule = s.planner.schedule;
  o.outer_iterations = s.planner.outer_iterations;
  o.inner_iterations = s.planner.inner_iterations;
  o.init = s.planner.init;
  o.n_search = s.planner.n_search;
  o.milp.time_limit_s = s.planner.milp_time_limit_s;
  o.milp.relative_gap = s.planner.milp_relative_gap;
  o.milp.max_nodes = s.planner.milp_max_nodes;
  o.sca.rate_bound = s.planner.sca.rate_bound;
  o.sca.relay_power = s.planner.sca.relay_power;
  return o;
}

int max_ris_elements(const Scenario& s) {
  const double side = s.radio.wavelength_m / 10.0;  // A_re = lambda/10 x lambda/10 (Table I)
  // Clamped: a tiny wavelength on a large frame would otherwise overflow int.
  return static_cast<int>(
      std::min(std::floor(s.uav.frame_area_m2 / (side * side) + 1e-9), kMaxPayloadCount));
}

int max_fdr_antennas(const Scenario& s) {
  // ULA at lambda/2 along the diagonal of a square frame of area A_UAV (Sec. IV).
  const double diagonal = std::sqrt(2.0 * s.uav.frame_area_m2);
  return static_cast<int>(std::min(std::floor(diagonal / (s.radio.wavelength_m / 2.0) + 1e-9),
                                   kMaxPayloadCount)) +
         1;
}

}  // namespace skyrelay::scenarios
