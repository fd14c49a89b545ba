#pragma once
// The scenario schema: every YAML key of a scenario file, one row each, in the order
// to_yaml writes them. Defaults are the Scenario struct's initialisers (the paper's
// Tables I-II), so the table and the struct cannot disagree. Sections (`uav:`,
// `render:`, ...) are the dotted prefixes of the keys: adding a section is adding its
// rows (and its fields to Scenario). Checks that involve several keys are cross_checks().

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "schema_kinds.hpp"
#include "skyrelay/planner/power.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "vehicles.hpp"

namespace skyrelay::scenarios::detail {

/// Motors the file can name (Table I, common/thrust_power_fit.hpp).
inline const std::vector<MotorSpec>& known_motors() {
  static const std::vector<MotorSpec> motors = {motor_mn505s_kv320(), motor_at4130_kv230()};
  return motors;
}

/// `uav.motor: auto`: the paper flies the heavier RIS on MN505-s KV320 and the FDR on
/// AT4130 KV230 (Sec. V).
inline MotorSpec auto_motor(PayloadType payload) {
  return known_motors()[payload == PayloadType::ris ? 0 : 1];
}

inline std::string motor_coefficients_text(const MotorSpec& m) {
  return "{c1_w_per_kg2: " + format_double(m.c1_w_per_kg2) +
         ", c2_w_per_kg: " + format_double(m.c2_w_per_kg) + ", c3_w: " + format_double(m.c3_w) +
         "}";
}

/// `uav.motor`: auto, a known motor's name, or a coefficient map (then named "custom").
inline Row motor_row() {
  const std::vector<std::string> coefficient_keys = {"c1_w_per_kg2", "c2_w_per_kg", "c3_w"};
  std::vector<std::string> names = {"auto"};
  for (const auto& m : known_motors()) names.push_back(m.name);
  const std::string expected =
      "one of " + join(names, "|") + " or a map {" + join(coefficient_keys, ", ") + "}";
  Row r{"uav.motor",
        expected,
        "thrust power fit of eq. (17), P_th = c1 W^2 + c2 W + c3 (W in kg); auto = the "
        "paper's motor for the payload",
        {},
        {},
        {}};
  r.read = [=](const YAML::Node& n, Scenario& s, ItemLines&) {
    if (n.IsScalar()) {
      if (n.Scalar() == "auto") {
        s.uav.motor_auto = true;
        s.uav.motor = {};
        return;
      }
      for (const auto& m : known_motors()) {
        if (n.Scalar() == m.name) {
          s.uav.motor_auto = false;
          s.uav.motor = m;
          return;
        }
      }
      std::string message = "expected " + expected + ", got " + describe(n);
      if (auto near = nearest(n.Scalar(), names)) message += "; did you mean `" + *near + "`?";
      throw ValueError{"", message};
    }
    if (!n.IsMap()) throw ValueError{"", "expected " + expected + ", got " + describe(n)};
    MotorSpec m{"custom", 0.0, 0.0, 0.0};
    double* slots[] = {&m.c1_w_per_kg2, &m.c2_w_per_kg, &m.c3_w};
    bool seen[3] = {false, false, false};
    for (const auto& kv : n) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : describe(kv.first);
      std::size_t i = 0;
      while (i < coefficient_keys.size() && coefficient_keys[i] != k) ++i;
      if (i == coefficient_keys.size()) {
        std::string message = "unknown motor coefficient; expected " + join(coefficient_keys, ", ");
        if (auto near = nearest(k, coefficient_keys)) {
          message += "; did you mean `" + *near + "`?";
        }
        throw ValueError{"." + k, message, line_of(kv.first)};
      }
      if (seen[i]) throw ValueError{"." + k, "duplicate key", line_of(kv.first)};
      seen[i] = true;
      // Bounded so that no mass in range gives a power that overflows.
      *slots[i] = read_finite(kv.second, "a number in [-1e6, 1e6]", "." + k);
      if (std::abs(*slots[i]) > 1e6) {
        throw ValueError{"." + k,
                         "expected a number in [-1e6, 1e6], got " + format_double(*slots[i]),
                         line_of(kv.second)};
      }
    }
    for (std::size_t i = 0; i < coefficient_keys.size(); ++i) {
      if (!seen[i]) {
        throw ValueError{"", "expected a map with all of " + join(coefficient_keys, ", ") +
                                 ", got none for " + coefficient_keys[i]};
      }
    }
    s.uav.motor_auto = false;
    s.uav.motor = m;
  };
  r.write = [](const Scenario& s) {
    if (s.uav.motor_auto) {
      // Written as `auto` so that reloading with another payload.type re-picks the motor.
      const MotorSpec m = auto_motor(s.payload.type);
      Written w = written("auto");
      w.note = "resolved: " + m.name + " " + motor_coefficients_text(m);
      return w;
    }
    for (const auto& m : known_motors()) {
      if (s.uav.motor.name == m.name && s.uav.motor.c1_w_per_kg2 == m.c1_w_per_kg2 &&
          s.uav.motor.c2_w_per_kg == m.c2_w_per_kg && s.uav.motor.c3_w == m.c3_w) {
        return written(m.name);
      }
    }
    return written(motor_coefficients_text(s.uav.motor));
  };
  r.check = [](const Scenario&) { return std::vector<Finding>{}; };
  return r;
}

/// `ground_nodes.positions_m`: a list of [x, y]; overrides random placement.
inline Row positions_row() {
  const std::string expected = "a list of [x, y] positions";
  Row r{"ground_nodes.positions_m",
        expected,
        "GN positions [x, y], m; when listed they replace random placement and "
        "ground_nodes.count follows the list",
        {},
        {},
        {}};
  r.read = [expected](const YAML::Node& n, Scenario& s, ItemLines& lines) {
    if (!n.IsSequence()) throw ValueError{"", "expected " + expected + ", got " + describe(n)};
    if (n.size() == 0) throw ValueError{"", "expected at least 1 [x, y] position, got []"};
    std::vector<Eigen::Vector2d> positions;
    for (std::size_t i = 0; i < n.size(); ++i) {
      std::string suffix = "[";  // appended: GCC 12 warns falsely (-Wrestrict) on "[" + ...
      suffix += std::to_string(i);
      suffix += ']';
      positions.push_back(read_point<2>(n[i], "[x, y] (2 numbers)", suffix));
      lines[suffix] = line_of(n[i]);
    }
    s.ground_nodes.positions_m = std::move(positions);
    s.ground_nodes.positions_explicit = true;
  };
  r.write = [](const Scenario& s) {
    Written w;
    for (const auto& p : s.ground_nodes.positions_m) w.items.push_back(point_text(p));
    if (w.items.empty()) w.value = "[]";
    if (!s.ground_nodes.positions_explicit) {
      // Placed positions stay derived from the seed on reload (a Monte Carlo run that
      // changes `seed` must move them); uncommenting pins them.
      w.commented = true;
      w.note = "these were placed from `seed`; uncomment to pin them";
    }
    return w;
  };
  r.check = [](const Scenario&) { return std::vector<Finding>{}; };
  return r;
}

/// `uav.max_accel_mps2`: a number in (0, 100], or `none` (stored as infinity: the paper's planner,
/// whose velocity may jump at a slot boundary).
inline Row max_accel_row() {
  const Bound<double> bound = above_up_to(0.0, 100.0);
  const std::string expected = bound.expected + " or none";
  Row r{"uav.max_accel_mps2",
        expected,
        "acceleration limit of the planned waypoints, m/s^2 (at most "
        "physics.max_reference_accel_mps2, so the flight follows the plan's timeline); none: "
        "no limit (the paper)",
        {},
        {},
        {}};
  r.read = [expected](const YAML::Node& n, Scenario& s, ItemLines&) {
    if (n.IsScalar() && n.Tag() != "!" && n.Scalar() == "none") {
      s.uav.max_accel_mps2 = std::numeric_limits<double>::infinity();
      return;
    }
    s.uav.max_accel_mps2 = read_finite(n, expected);
  };
  r.write = [](const Scenario& s) {
    return written(std::isinf(s.uav.max_accel_mps2) ? "none" : format_double(s.uav.max_accel_mps2));
  };
  r.check = [bound](const Scenario& s) {
    std::vector<Finding> out;
    const double a = s.uav.max_accel_mps2;
    if (!std::isinf(a) && !bound.ok(a)) {
      out.push_back({"", "expected " + bound.expected + " or none, got " + format_double(a)});
    }
    return out;
  };
  return r;
}

/// choice() options from a choice's name table (common/names.hpp).
template <class E, std::size_t N>
std::vector<std::pair<std::string, E>> options_of(
    const std::array<std::pair<std::string_view, E>, N>& table) {
  std::vector<std::pair<std::string, E>> out;
  for (const auto& [name, value] : table) out.emplace_back(std::string(name), value);
  return out;
}

/// Every key, in file order.
inline const std::vector<Row>& schema() {
  static const std::vector<Row> rows = [] {
    std::vector<Row> t;
    t.push_back(choice<Profile>(
        SKYRELAY_FIELD(profile), options_of(kProfileNames),
        "the defaults every other key starts from: vehicle (the vehicle that flies: its own "
        "power, first-principles physics, an energy reserve, dynamics limits) or paper (every "
        "assumption of the paper: its power model flown as its fit, no reserve, no acceleration "
        "limit, no take-off or landing); keys given here still override it"));
    t.push_back(unsigned64(SKYRELAY_FIELD(seed),
                           "seed of every random draw (GN placement: derive_seed(seed, 0))"));

    t.push_back(real(SKYRELAY_FIELD(area.side_m), above_up_to(0.0, 1e5),
                     "L: side of the square area [-L/2, L/2]^2 centred on the BS, m (Sec. V)"));

    // At most 10^4 GNs: the resolved scenario (to_yaml, with every position written out, as
    // in a run log) then stays about 0.5 MiB, well inside the file limit kMaxInputFileBytes.
    t.push_back(
        integer(SKYRELAY_FIELD(ground_nodes.count), integer_in(1, 10'000),
                "K: number of GNs (Table II); follows positions_m when only that is given"));
    t.push_back(positions_row());
    t.push_back(real(SKYRELAY_FIELD(ground_nodes.height_m), in_range(0.0, 1e4),
                     "GN antenna height, m (paper: 0)"));

    t.push_back(point<3>(SKYRELAY_FIELD(base_station.position_m), in_range(-1e5, 1e5),
                         "l_BS = [x, y, H_BS], m; the UAV's charging station (Table II)"));

    t.push_back(
        real(SKYRELAY_FIELD(uav.altitude_m), above_up_to(0.0, 1e4), "H_u: flight altitude, m"));
    t.push_back(real(SKYRELAY_FIELD(uav.mass_kg), above_up_to(0.0, 1e3),
                     "U_w: frame *with* battery, kg (Table I)"));
    t.push_back(real(SKYRELAY_FIELD(uav.battery_weight_kg), in_range(0.0, 1e3),
                     "B_w: battery, kg; informational, already part of mass_kg"));
    t.push_back(real(SKYRELAY_FIELD(uav.max_speed_kmh), above_up_to(0.0, 1e3), "v_max, km/h"));
    t.push_back(max_accel_row());
    t.push_back(real(SKYRELAY_FIELD(uav.max_thrust_kg), above_up_to(0.0, 1e4), "T_max, kg"));
    // Up to 10 kWh: far beyond any multirotor's pack, small enough that no energy overflows.
    t.push_back(
        real(SKYRELAY_FIELD(uav.battery_wh), above_up_to(0.0, 1e4), "B_c: battery capacity, Wh"));
    t.push_back(motor_row());
    t.push_back(real(SKYRELAY_FIELD(uav.drag_coefficient), in_range(0.0, 10.0),
                     "C_d: drag shape coefficient"));
    t.push_back(
        real(SKYRELAY_FIELD(uav.frame_area_m2), above_up_to(0.0, 100.0),
             "A_UAV: frame area, m^2 (0.5 m x 0.5 m); bounds RIS elements and FDR antennas"));
    t.push_back(real(SKYRELAY_FIELD(uav.navigation_power_w), in_range(0.0, 1e5),
                     "P_tr: navigation electronics, W"));
    {
      std::vector<std::string> names = {"auto"};
      for (const auto& n : vehicle_names()) names.push_back(n);
      t.push_back(choice(SKYRELAY_FIELD(uav.vehicle), names,
                         "vehicle file (physics/vehicles) of the bemt physics: motor, propeller, "
                         "frame drag, battery; auto = mn505s for the RIS, at4130 for the FDR"));
    }

    t.push_back(real(SKYRELAY_FIELD(environment.air_density_kgpm3), above_up_to(0.0, 10.0),
                     "rho_a: air density, kg/m^3"));
    t.push_back(real(SKYRELAY_FIELD(environment.wind_speed_mps), in_range(0.0, 100.0),
                     "v_a: average wind speed, m/s (light air)"));
    t.push_back(
        real(SKYRELAY_FIELD(environment.gravity_mps2), above_up_to(0.0, 100.0), "g, m/s^2"));
    t.push_back(real(SKYRELAY_FIELD(environment.wind_direction_deg), in_range(-360.0, 360.0),
                     "direction the mean wind blows towards, degrees from +x (physics)"));
    t.push_back(boolean(SKYRELAY_FIELD(environment.turbulence),
                        "seeded Dryden turbulence on top of the mean wind (physics)"));
    t.push_back(real(SKYRELAY_FIELD(environment.turbulence_w20_mps), in_range(0.0, 100.0),
                     "wind speed at 20 ft that sets the Dryden intensity, m/s"));

    t.push_back(choice<PayloadType>(SKYRELAY_FIELD(payload.type), options_of(kPayloadTypeNames),
                                    "ris (reconfigurable intelligent surface) or fdr "
                                    "(full-duplex decode-and-forward relay)"));
    t.push_back(integer(SKYRELAY_FIELD(payload.elements), integer_in(0, 10'000'000),
                        "M: RIS elements of lambda/10 x lambda/10; 1..max_ris_elements (1600)"));
    t.push_back(real(SKYRELAY_FIELD(payload.element_weight_kg), in_range(0.0, 10.0),
                     "E_w: weight per RIS element, kg"));
    t.push_back(real(SKYRELAY_FIELD(payload.element_power_w), in_range(0.0, 100.0),
                     "P_e: power per RIS element, W (Table I's P_n)"));
    t.push_back(real(SKYRELAY_FIELD(payload.controller_power_w), in_range(0.0, 1e4),
                     "P_ct: RIS controller power, W (Table I's P_c)"));
    t.push_back(integer(SKYRELAY_FIELD(payload.antennas), integer_in(0, 10'000),
                        "A_n = A_t + A_r: FDR antennas, split evenly; 2..max_fdr_antennas (12)"));
    t.push_back(real(SKYRELAY_FIELD(payload.antenna_weight_kg), in_range(0.0, 100.0),
                     "A_w: weight per FDR antenna, kg"));
    t.push_back(real(SKYRELAY_FIELD(payload.transceiver_power_w), in_range(0.0, 1e4),
                     "P_R^C: transceiver power per FDR antenna, W"));
    t.push_back(real(SKYRELAY_FIELD(payload.pa_inverse_efficiency), in_range(1.0, 1e3),
                     "alpha: inverse of the power amplifier's drain efficiency"));
    t.push_back(real(SKYRELAY_FIELD(payload.relay_max_power_dbm), in_range(-100.0, 80.0),
                     "P_max: FDR maximum transmit power, dBm"));
    t.push_back(real(SKYRELAY_FIELD(payload.sic_db), in_range(-300.0, 0.0),
                     "omega: residual self-interference after SIC, dB"));

    t.push_back(real(
        SKYRELAY_FIELD(radio.noise_power_dbm), in_range(-250.0, 50.0),
        "sigma^2, dBm; the captions' dB read as dBW (MODEL_NOTES): Figs. 3-4 -114, Figs. 5-7 -84"));
    t.push_back(real(SKYRELAY_FIELD(radio.bandwidth_hz), above_up_to(0.0, 1e12), "B, Hz"));
    t.push_back(
        real(SKYRELAY_FIELD(radio.gn_tx_power_dbm), in_range(-100.0, 80.0), "P_t: GN power, dBm"));
    t.push_back(real(SKYRELAY_FIELD(radio.snr_threshold_db), in_range(-100.0, 100.0),
                     "gamma_thr, dB (not given in the paper)"));
    t.push_back(real(SKYRELAY_FIELD(radio.wavelength_m), in_range(1e-4, 1e3), "lambda, m"));
    t.push_back(real(SKYRELAY_FIELD(radio.reference_distance_m), above_up_to(0.0, 1e3), "d_0, m"));
    t.push_back(real(SKYRELAY_FIELD(radio.path_loss_exponent), above_up_to(0.0, 10.0), "n_p"));
    t.push_back(real(SKYRELAY_FIELD(radio.gn_antenna_gain_db), in_range(-100.0, 100.0), "G_t, dB"));
    t.push_back(real(SKYRELAY_FIELD(radio.bs_antenna_gain_db), in_range(-100.0, 100.0), "G_r, dB"));
    t.push_back(boolean(SKYRELAY_FIELD(radio.attitude_aware),
                        "links from the flown pose: RIS element pattern, array and phase "
                        "alignment, FDR antenna patterns (docs/RADIO.md); false = the paper's "
                        "ideal orientation"));
    t.push_back(choice<radio::Channel>(
        SKYRELAY_FIELD(radio.channel), options_of(radio::kChannelNames),
        "hops: free_space (the paper's) or air_to_ground (Al-Hourani probabilistic line of "
        "sight + Rician fading, drawn per slot from derive_seed(seed, 2))"));
    t.push_back(integer(SKYRELAY_FIELD(radio.ris.rows), integer_in(0, 10'000'000),
                        "RIS element rows (panel y), a divisor of payload.elements; columns = "
                        "M / rows; 0 = the largest divisor <= sqrt(M)"));
    t.push_back(real(SKYRELAY_FIELD(radio.ris.spacing_m), above_up_to(0.0, 10.0),
                     "RIS element pitch, m (lambda/10 of Table I)"));
    t.push_back(real(SKYRELAY_FIELD(radio.ris.pattern_q), in_range(0.0, 100.0),
                     "q of the RIS element power pattern cos^q(theta) (Tang et al. 2021: 3)"));
    t.push_back(real(SKYRELAY_FIELD(radio.ris.element_gain_db), in_range(-100.0, 100.0),
                     "G_e: RIS element gain, dB; lossless cos^q: 10 log10(2 (q + 1))"));
    t.push_back(point<3>(SKYRELAY_FIELD(radio.ris.mount_rpy_deg), in_range(-360.0, 360.0),
                         "panel frame in the body frame as [roll, pitch, yaw], degrees; the "
                         "panel faces its z axis; [180, 0, 0] faces down"));
    t.push_back(choice<radio::PhaseTracking>(
        SKYRELAY_FIELD(radio.ris.phase_tracking), options_of(radio::kPhaseTrackingNames),
        "RIS phases aligned once per slot at the plan's nominal pose (the paper), or at every "
        "step to the flown pose"));
    t.push_back(choice<radio::AntennaPattern>(
        SKYRELAY_FIELD(radio.fdr.pattern), options_of(radio::kAntennaPatternNames),
        "FDR antenna power pattern, fixed in the body frame: isotropic (the paper) or cos_q "
        "(patch-like, gain 2 (q + 1) cos^q)"));
    t.push_back(real(SKYRELAY_FIELD(radio.fdr.pattern_q), in_range(0.0, 100.0),
                     "q of the FDR cos_q antenna pattern"));
    t.push_back(
        point<3>(SKYRELAY_FIELD(radio.fdr.boresight_body), in_range(-1e6, 1e6),
                 "FDR antenna boresight in the body frame (normalised); [0, 0, -1] = down"));
    t.push_back(choice<radio::A2gEnvironment>(
        SKYRELAY_FIELD(radio.a2g.environment), options_of(radio::kA2gEnvironmentNames),
        "air_to_ground: Al-Hourani et al. (IEEE WCL 2014) environment"));
    t.push_back(real(SKYRELAY_FIELD(radio.a2g.rician_k_db), in_range(-100.0, 100.0),
                     "air_to_ground: Rician K factor in line of sight, dB (Rayleigh out of it)"));

    t.push_back(choice<planner::Algorithm>(SKYRELAY_FIELD(planner.algorithm),
                                           options_of(planner::kAlgorithmNames),
                                           "trajectory: hover, a benchmark shape, or Algorithm 1"));
    t.push_back(choice<planner::ScheduleKind>(
        SKYRELAY_FIELD(planner.schedule), options_of(planner::kScheduleNames),
        "TDMA schedule: nearest-first floor(N/K) slots each, or optimised"));
    t.push_back(choice<planner::PowerModelKind>(
        SKYRELAY_FIELD(planner.power_model), options_of(planner::kPowerModelNames),
        "power model the planner budgets with: paper (eqs. (17)-(20)), kinematic "
        "(thrust from each slot's acceleration), zeng (Zeng et al.'s "
        "rotary-wing P(V)) or physics (the vehicle's own steady-flight power, from its "
        "rotors, motors and drag)"));
    t.push_back(
        real(SKYRELAY_FIELD(planner.slot_s), above_up_to(0.0, 3600.0), "delta_t: slot length, s"));
    t.push_back(real(SKYRELAY_FIELD(planner.energy_reserve_fraction), in_range(0.0, 0.9),
                     "share of the battery kept unplanned: every plan fits "
                     "(1 - fraction) of uav.battery_wh"));
    t.push_back(integer(SKYRELAY_FIELD(planner.outer_iterations), integer_in(1, 10'000),
                        "iter_1 of Algorithm 1"));
    t.push_back(integer(SKYRELAY_FIELD(planner.inner_iterations), integer_in(1, 10'000),
                        "iter_2 of Algorithm 1"));
    t.push_back(choice<planner::Init>(
        SKYRELAY_FIELD(planner.init), options_of(planner::kInitNames),
        "Algorithm 1's initial trajectory (tour: visit every GN; best: the best of all)"));
    t.push_back(choice<planner::NSearch>(
        SKYRELAY_FIELD(planner.n_search), options_of(planner::kNSearchNames),
        "search over N in [N_min, N_max]: golden section + local, or every N"));
    t.push_back(choice<planner::RateBound>(
        SKYRELAY_FIELD(planner.sca.rate_bound), options_of(planner::kRateBoundNames),
        "rate bound Algorithm 1's SCA step maximises: exact (tangent of log2(1 + gamma), a "
        "global under-estimator) or high_snr (the paper's log2(gamma) of PQ.4)"));
    t.push_back(choice<planner::RelayPowerBound>(
        SKYRELAY_FIELD(planner.sca.relay_power), options_of(planner::kRelayPowerBoundNames),
        "FDR relay power in the SCA step: tracking (follows the move, keeps the hops "
        "balanced) or fixed (at the iterate's Remark 1 value, as in the paper's PQ.4-FDR)"));
    t.push_back(real(SKYRELAY_FIELD(planner.milp_time_limit_s), above_up_to(0.0, 86400.0),
                     "wall-clock safety limit of each MILP schedule solve (CBC), s; results "
                     "stopped by it depend on the machine's load"));
    t.push_back(real(SKYRELAY_FIELD(planner.milp_relative_gap), in_range(0.0, 1.0),
                     "relative gap at which a MILP schedule solve stops"));
    t.push_back(integer(SKYRELAY_FIELD(planner.milp_max_nodes), integer_in(0, 1'000'000'000),
                        "branch-and-bound node limit of a MILP solve (0: none); unlike the time "
                        "limit it makes results independent of machine load"));
    t.push_back(boolean(SKYRELAY_FIELD(planner.attitude_aware),
                        "price the steady-flight tilt (drag in the mean wind at each slot's "
                        "speed) in the planned links; needs radio.attitude_aware"));
    t.push_back(integer(SKYRELAY_FIELD(planner.replan_every_slots), integer_in(0, 1'000'000),
                        "in flight, every this many slots re-solve the remaining schedule from "
                        "the bits delivered and the energy left, pulling the rest of the path "
                        "towards the BS if the battery runs ahead of plan (0: off)"));

    t.push_back(choice<Engine>(SKYRELAY_FIELD(physics.engine), options_of(kEngineNames),
                               "kinematic playback of the plan, or Bullet rigid-body dynamics"));
    t.push_back(real(SKYRELAY_FIELD(physics.step_s), in_range(1e-5, 10.0),
                     "simulation step, s; the radio is evaluated every step"));
    t.push_back(real(SKYRELAY_FIELD(physics.log_rate_hz), above_up_to(0.0, 1e5),
                     "rate of the logged time series, Hz (at most 1 / step_s)"));
    t.push_back(real(SKYRELAY_FIELD(physics.controller_rate_hz), above_up_to(0.0, 1e5),
                     "controller update rate, Hz (step_s times it must divide 1)"));
    t.push_back(real(SKYRELAY_FIELD(physics.motor_time_constant_s), above_up_to(0.0, 10.0),
                     "first-order thrust lag of each rotor, s"));
    t.push_back(real(SKYRELAY_FIELD(physics.yaw_moment_coefficient_m), in_range(0.0, 1.0),
                     "rotor reaction torque per newton of thrust, m"));
    t.push_back(real(SKYRELAY_FIELD(physics.frame_height_m), above_up_to(0.0, 10.0),
                     "frame box height for the inertia, m"));
    t.push_back(real(
        SKYRELAY_FIELD(physics.rotor_drag_coefficient_spm), in_range(0.0, 10.0),
        "linear rotor drag k, F = -k (sum of thrust) v_rel in the rotor plane, s/m (0 = off)"));
    t.push_back(boolean(SKYRELAY_FIELD(physics.inflow_model),
                        "momentum-theory inflow: induced power falls with airspeed"));
    t.push_back(real(SKYRELAY_FIELD(physics.rotor_radius_m), above_up_to(0.0, 10.0),
                     "rotor radius for the inflow model, m"));
    t.push_back(real(SKYRELAY_FIELD(physics.max_reference_accel_mps2), above_up_to(0.0, 100.0),
                     "acceleration limit of the smoothed reference, m/s^2"));
    t.push_back(real(SKYRELAY_FIELD(physics.gain_position_1ps2), above_up_to(0.0, 1e4),
                     "controller position gain k_p, 1/s^2"));
    t.push_back(real(SKYRELAY_FIELD(physics.gain_velocity_1ps), above_up_to(0.0, 1e3),
                     "controller velocity gain k_v, 1/s"));
    t.push_back(real(SKYRELAY_FIELD(physics.gain_integral_1ps3), in_range(0.0, 1e4),
                     "controller position-integral gain k_i, 1/s^3"));
    t.push_back(real(SKYRELAY_FIELD(physics.gain_attitude_1ps2), above_up_to(0.0, 1e6),
                     "controller attitude gain k_R, 1/s^2"));
    t.push_back(real(SKYRELAY_FIELD(physics.gain_rate_1ps), above_up_to(0.0, 1e4),
                     "controller body-rate gain k_omega, 1/s"));
    t.push_back(real(SKYRELAY_FIELD(physics.max_tilt_deg), above_up_to(0.0, 89.0),
                     "largest commanded tilt, degrees"));
    t.push_back(choice<PowerSource>(
        SKYRELAY_FIELD(physics.power), options_of(physics::kPowerSourceNames),
        "motor power: bemt (blade-element rotors, brushless motors, battery circuit, from "
        "uav.vehicle) or table_fit (the paper's Table I fit per motor, like for like)"));
    t.push_back(choice<GainsMode>(
        SKYRELAY_FIELD(physics.gains), options_of(kGainsModeNames),
        "controller gains: auto (from the rotor time constant, stable for every vehicle) or "
        "manual (the physics.gain_* keys, checked for stability)"));
    t.push_back(real(SKYRELAY_FIELD(physics.landing_speed_mps), above_up_to(0.0, 100.0),
                     "ground contact faster than this is a crash, m/s"));
    t.push_back(real(SKYRELAY_FIELD(physics.crash_tilt_deg), above_up_to(0.0, 180.0),
                     "tilt beyond this is a crash, degrees"));
    t.push_back(choice<physics::BatteryFailsafe>(
        SKYRELAY_FIELD(physics.battery_failsafe), options_of(physics::kBatteryFailsafeNames),
        "battery failsafe: land (at the critical level, where it is), return (at the low level "
        "to the BS, then land; at the critical level land where it is) or none (fly to the "
        "cut-off, which stops the motors in the air)"));
    t.push_back(real(SKYRELAY_FIELD(physics.battery_low_soc), in_range(0.0, 0.9),
                     "failsafe low level, state of charge (PX4 BAT_LOW_THR)"));
    t.push_back(real(SKYRELAY_FIELD(physics.battery_critical_soc), in_range(0.0, 0.9),
                     "failsafe critical level, state of charge (PX4 BAT_CRIT_THR)"));
    t.push_back(real(SKYRELAY_FIELD(physics.battery_emergency_soc), in_range(0.0, 0.9),
                     "failsafe emergency level, state of charge (PX4 BAT_EMERGEN_THR)"));

    t.push_back(boolean(SKYRELAY_FIELD(mission.takeoff_landing),
                        "take off from a pad beside the BS, climb, fly, descend and land, with "
                        "that energy counted (the paper starts and ends at altitude)"));
    t.push_back(real(SKYRELAY_FIELD(mission.climb_speed_mps), above_up_to(0.0, 100.0),
                     "vertical speed of the climb and the descent, m/s"));
    t.push_back(real(SKYRELAY_FIELD(mission.pad_offset_m), in_range(0.0, 1e4),
                     "distance of the take-off pad from the BS along +x, m"));

    t.push_back(
        boolean(SKYRELAY_FIELD(render.enabled),
                "render the flight at the end of `skyrelay run` (frames, video into --out)"));
    t.push_back(choice<render::CameraKind>(
        SKYRELAY_FIELD(render.camera), options_of(render::kCameraNames),
        "camera: behind the UAV, map of the area, or circling the area"));
    t.push_back(integer(SKYRELAY_FIELD(render.width_px), integer_in(16, 8192), "frame width, px"));
    t.push_back(
        integer(SKYRELAY_FIELD(render.height_px), integer_in(16, 8192), "frame height, px"));
    t.push_back(real(SKYRELAY_FIELD(render.fps), above_up_to(0.0, 1e3), "video frames per second"));
    t.push_back(real(SKYRELAY_FIELD(render.speed), above_up_to(0.0, 1e5),
                     "flight seconds per video second"));
    t.push_back(choice<render::VideoFormat>(
        SKYRELAY_FIELD(render.video), options_of(render::kVideoFormatNames),
        "mp4 (H.264 through the ffmpeg program) or none (PNG frames only)"));
    return t;
  }();
  return rows;
}

/// One-line comments written above each section by to_yaml.
inline const std::vector<std::pair<std::string, std::string>>& section_docs() {
  static const std::vector<std::pair<std::string, std::string>> docs = {
      {"area", "the square area served"},
      {"ground_nodes", "GNs (uplink transmitters)"},
      {"base_station", "the BS, also the UAV's take-off and landing point"},
      {"uav", "the vehicle and its power model (Table I)"},
      {"environment", "air and gravity (Table I)"},
      {"payload", "RIS or FDR (Tables I-II)"},
      {"radio", "links (Table II)"},
      {"radio.ris", "the RIS as a planar array with a cos^q element pattern (attitude_aware)"},
      {"radio.fdr", "the FDR's antenna pattern (attitude_aware)"},
      {"radio.a2g", "the air_to_ground channel"},
      {"planner", "trajectory and schedule"},
      {"physics", "co-simulation"},
      {"render", "offscreen frames and video of the flight (docs/RENDER.md)"},
  };
  return docs;
}

/// A violated relation between keys. keys.front() is the key named in the error; the
/// loader points at the line where it was set, or else where the last of the others was.
struct CrossFinding {
  std::vector<std::string> keys;
  std::string message;
};

struct CrossCheck {
  std::function<std::vector<CrossFinding>(const Scenario&)> check;
};

/// Relations between keys; run after every row's own check passed and GNs are placed.
inline const std::vector<CrossCheck>& cross_checks() {
  using F = std::vector<CrossFinding>;
  static const std::vector<CrossCheck> checks = {
      {[](const Scenario& s) {
        F out;
        if (s.payload.type != PayloadType::ris) return out;
        const int max_elements = max_ris_elements(s);
        if (s.payload.elements < 1 || s.payload.elements > max_elements) {
          out.push_back(
              {{"payload.elements", "payload.type", "uav.frame_area_m2", "radio.wavelength_m"},
               "expected 1 to " + std::to_string(max_elements) +
                   " RIS elements (max_ris_elements: lambda/10 x lambda/10 elements on "
                   "uav.frame_area_m2 = " +
                   format_double(s.uav.frame_area_m2) +
                   " at radio.wavelength_m = " + format_double(s.radio.wavelength_m) +
                   "), got payload.elements = " + std::to_string(s.payload.elements)});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        if (s.payload.type != PayloadType::fdr) return out;
        const int max_antennas = max_fdr_antennas(s);
        if (s.payload.antennas < 2 || s.payload.antennas > max_antennas) {
          out.push_back(
              {{"payload.antennas", "payload.type", "uav.frame_area_m2", "radio.wavelength_m"},
               "expected 2 (one to transmit, one to receive) to " + std::to_string(max_antennas) +
                   " FDR antennas (max_fdr_antennas: lambda/2 spacing along the diagonal "
                   "of uav.frame_area_m2 = " +
                   format_double(s.uav.frame_area_m2) +
                   " at radio.wavelength_m = " + format_double(s.radio.wavelength_m) +
                   "), got payload.antennas = " + std::to_string(s.payload.antennas)});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        const double payload_kg = payload_weight_kg(s);
        const double total_kg = s.uav.mass_kg + payload_kg;
        if (total_kg >= s.uav.max_thrust_kg) {
          const bool ris = s.payload.type == PayloadType::ris;
          const std::string count_key = ris ? "payload.elements" : "payload.antennas";
          const std::string weight_key =
              ris ? "payload.element_weight_kg" : "payload.antenna_weight_kg";
          out.push_back(
              {{count_key, weight_key, "uav.mass_kg", "uav.max_thrust_kg", "payload.type"},
               "expected frame + payload below uav.max_thrust_kg = " +
                   format_double(s.uav.max_thrust_kg) + " kg, got uav.mass_kg " +
                   format_double(s.uav.mass_kg) + " kg + payload " + format_double(payload_kg) +
                   " kg (" + count_key + " x " + weight_key + ") = " + format_double(total_kg) +
                   " kg: the UAV cannot lift off"});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        // The fitted thrust power must be positive where the UAV actually hovers.
        const double w = s.uav.mass_kg + payload_weight_kg(s);
        const double p = s.uav.motor.power_w(w);
        if (!(p > 0.0)) {
          out.push_back(
              {{"uav.motor", "uav.mass_kg", "payload.type"},
               "expected a motor fit with positive thrust power at the hover weight W = " +
                   format_double(w) + " kg, got c1 W^2 + c2 W + c3 = " + format_double(p) + " W"});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        if (s.payload.type == PayloadType::ris && s.radio.ris.rows > 0 &&
            s.payload.elements % s.radio.ris.rows != 0) {
          out.push_back(
              {{"radio.ris.rows", "payload.elements"},
               "expected a divisor of payload.elements = " + std::to_string(s.payload.elements) +
                   " (columns = M / rows), got " + std::to_string(s.radio.ris.rows)});
        }
        if (!(s.radio.fdr.boresight_body.norm() > 1e-9)) {
          out.push_back(
              {{"radio.fdr.boresight_body"},
               "expected a non-zero direction, got " + point_text(s.radio.fdr.boresight_body)});
        }
        if (s.planner.attitude_aware && !s.radio.attitude_aware) {
          out.push_back({{"planner.attitude_aware", "radio.attitude_aware"},
                         "expected radio.attitude_aware = true (the planner prices the tilt in "
                         "the attitude-aware link), got false"});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        if (s.uav.battery_weight_kg >= s.uav.mass_kg) {
          out.push_back(
              {{"uav.battery_weight_kg", "uav.mass_kg"},
               "expected the battery to be part of uav.mass_kg = " + format_double(s.uav.mass_kg) +
                   " kg, got uav.battery_weight_kg = " + format_double(s.uav.battery_weight_kg) +
                   " kg"});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        const Eigen::Vector3d& bs = s.base_station.position_m;
        const double half = s.area.side_m / 2.0;
        if (std::abs(bs.x()) > half || std::abs(bs.y()) > half) {
          out.push_back({{"base_station.position_m", "area.side_m"},
                         "expected the BS inside the area [-" + format_double(half) + ", " +
                             format_double(half) + "]^2 m (area.side_m = " +
                             format_double(s.area.side_m) + "), got " + point_text(bs)});
        }
        if (bs.z() < 0.0) {
          out.push_back({{"base_station.position_m"},
                         "expected a BS height z >= 0 m, got " + point_text(bs)});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        const double bs_height_m = s.base_station.position_m.z();
        if (s.uav.altitude_m <= bs_height_m) {
          out.push_back({{"uav.altitude_m", "base_station.position_m"},
                         "expected an altitude above the BS height " + format_double(bs_height_m) +
                             " m (base_station.position_m z), got " +
                             format_double(s.uav.altitude_m)});
        }
        if (s.uav.altitude_m <= s.ground_nodes.height_m) {
          out.push_back({{"uav.altitude_m", "ground_nodes.height_m"},
                         "expected an altitude above the GN height ground_nodes.height_m = " +
                             format_double(s.ground_nodes.height_m) + " m, got " +
                             format_double(s.uav.altitude_m)});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        const double half = s.area.side_m / 2.0;
        const auto& positions = s.ground_nodes.positions_m;
        for (std::size_t i = 0; i < positions.size(); ++i) {
          if (std::abs(positions[i].x()) > half || std::abs(positions[i].y()) > half) {
            out.push_back({{"ground_nodes.positions_m[" + std::to_string(i) + "]", "area.side_m"},
                           "expected a GN inside the area [-" + format_double(half) + ", " +
                               format_double(half) +
                               "]^2 m (area.side_m = " + format_double(s.area.side_m) + "), got " +
                               point_text(positions[i])});
          }
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        const auto& ph = s.physics;
        if (!(ph.battery_emergency_soc <= ph.battery_critical_soc &&
              ph.battery_critical_soc <= ph.battery_low_soc)) {
          out.push_back({{"physics.battery_low_soc", "physics.battery_critical_soc",
                          "physics.battery_emergency_soc"},
                         "expected emergency <= critical <= low, got " +
                             format_double(ph.battery_emergency_soc) + ", " +
                             format_double(ph.battery_critical_soc) + ", " +
                             format_double(ph.battery_low_soc)});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        if (!std::isinf(s.uav.max_accel_mps2) &&
            s.uav.max_accel_mps2 > s.physics.max_reference_accel_mps2) {
          out.push_back({{"uav.max_accel_mps2", "physics.max_reference_accel_mps2"},
                         "expected the planned acceleration limit no larger than the flight "
                         "reference's " +
                             format_double(s.physics.max_reference_accel_mps2) + " m/s^2, got " +
                             format_double(s.uav.max_accel_mps2) + " m/s^2"});
        }
        if (s.physics.step_s > s.planner.slot_s) {
          out.push_back({{"physics.step_s", "planner.slot_s"},
                         "expected a step no longer than planner.slot_s = " +
                             format_double(s.planner.slot_s) + " s, got " +
                             format_double(s.physics.step_s)});
        }
        // Relative tolerance: 1 / 1e-3 may be 999.9999999999999 in floating point.
        if (s.physics.log_rate_hz * s.physics.step_s > 1.0 + 1e-9) {
          out.push_back({{"physics.log_rate_hz", "physics.step_s"},
                         "expected at most one log sample per step, 1 / physics.step_s = " +
                             format_double(1.0 / s.physics.step_s) + " Hz, got " +
                             format_double(s.physics.log_rate_hz)});
        }
        return out;
      }},
      {[](const Scenario& s) {
        F out;
        // Manual gains must keep the attitude loop stable for this vehicle's rotors.
        if (s.physics.gains == GainsMode::manual && s.physics.engine == Engine::bullet) {
          if (auto why = unstable_manual_gains(s)) {
            out.push_back({{"physics.gain_rate_1ps", "physics.gain_attitude_1ps2", "physics.gains",
                            "uav.vehicle"},
                           *why});
          }
        }
        // The vehicle must hover with margin at the end of its battery (bemt) or at T_max.
        const HoverMargin m = hover_margin(s);
        if (m.thrust_to_weight < kMinThrustToWeight) {
          out.push_back({{"uav.mass_kg", "uav.vehicle", "physics.power", "payload.type"},
                         "expected a vehicle that can hover with margin (thrust / weight >= " +
                             format_double(kMinThrustToWeight) + "), got " + m.vehicle + " with " +
                             format_double(m.max_thrust_n / s.environment.gravity_mps2) +
                             " kg of thrust for " +
                             format_double(m.weight_n / s.environment.gravity_mps2) +
                             " kg (thrust / weight " + format_double(m.thrust_to_weight) +
                             "): lighten it by " +
                             format_double((m.weight_n - m.max_thrust_n / kMinThrustToWeight) /
                                           s.environment.gravity_mps2) +
                             " kg or choose a stronger vehicle"});
          return out;
        }
        // The pack must hold the hover load above its cut-off when full: a pack too small for
        // its vehicle sags through the cut-off at once (its C-rate says so).
        // (Only for a vehicle that lifts off: a heavier one is refused for that alone.)
        if (s.physics.engine == Engine::bullet && s.physics.power == PowerSource::bemt &&
            m.weight_n < s.uav.max_thrust_kg * s.environment.gravity_mps2) {
          const PackAtHover p = pack_at_hover(s);
          if (p.min_battery_wh > 0.0) {
            out.push_back(
                {{"uav.battery_wh", "uav.vehicle", "payload.type"},
                 "expected a pack that holds the hover load above its cut-off, got " +
                     format_double(s.uav.battery_wh) + " Wh (" + std::to_string(p.cells_series) +
                     "S" + std::to_string(p.cells_parallel) + "P, " + format_double(p.capacity_ah) +
                     " Ah, " + format_double(p.resistance_ohm) + " ohm) sagging to " +
                     format_double(p.loaded_v) + " V at the hover load of " +
                     format_double(p.hover_w) + " W (" + format_double(p.c_rate) +
                     "C) against a cut-off of " + format_double(p.cutoff_v) +
                     " V; the smallest pack that holds it is " + format_double(p.min_battery_wh) +
                     " Wh"});
          }
        }
        return out;
      }},
      {[](const Scenario& s) {
        // Work that grows with the input is bounded before any of it starts.
        F out;
        using W = WorkLimits;
        const int n_max = planner::max_slots(power_params(s), 0.0);
        const std::string n_text =
            "N_max = uav.battery_wh / (hover power x planner.slot_s) = " + std::to_string(n_max);
        if (n_max > W::kMaxSlots) {
          out.push_back({{"planner.slot_s", "uav.battery_wh"},
                         "expected at most " + std::to_string(W::kMaxSlots) + " slots, got " +
                             n_text + "; lengthen planner.slot_s or shrink uav.battery_wh"});
          return out;
        }
        const double links = double(s.ground_nodes.count) * n_max;
        if (links > W::kMaxLinkEvaluations) {
          out.push_back({{"ground_nodes.count", "planner.slot_s", "uav.battery_wh"},
                         "expected ground_nodes.count x N_max <= " +
                             format_double(W::kMaxLinkEvaluations) + " links per table, got " +
                             std::to_string(s.ground_nodes.count) + " GNs x " + n_text});
        }
        const double climb_s =
            s.mission.takeoff_landing ? 2.0 * s.uav.altitude_m / s.mission.climb_speed_mps : 0.0;
        const double flight_s = n_max * s.planner.slot_s + climb_s;
        const double steps = flight_s / s.physics.step_s;
        if (steps > W::kMaxPhysicsSteps) {
          out.push_back({{"physics.step_s", "uav.battery_wh"},
                         "expected a flight of at most " + format_double(W::kMaxPhysicsSteps) +
                             " physics steps, got up to " + format_double(flight_s) + " s / " +
                             format_double(s.physics.step_s) + " s = " + format_double(steps) +
                             " steps; lengthen physics.step_s or shrink uav.battery_wh"});
        }
        const double samples = flight_s * s.physics.log_rate_hz;
        if (samples > W::kMaxLoggedSamples) {
          out.push_back({{"physics.log_rate_hz", "uav.battery_wh"},
                         "expected at most " + format_double(W::kMaxLoggedSamples) +
                             " logged samples, got up to " + format_double(flight_s) + " s x " +
                             format_double(s.physics.log_rate_hz) +
                             " Hz = " + format_double(samples) + "; lower physics.log_rate_hz"});
        }
        return out;
      }},
  };
  return checks;
}

}  // namespace skyrelay::scenarios::detail
