// to_yaml writes every key, and loading its output reproduces the scenario exactly.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios {
namespace {

/// Names of the fields of Scenario that differ between a and b, compared exactly
/// (doubles with ==, no tolerance). Lists every field of the struct.
std::vector<std::string> differing_fields(const Scenario& a, const Scenario& b) {
  std::vector<std::string> out;
#define SKYRELAY_COMPARE(field) \
  if (!(a.field == b.field)) out.push_back(#field)
  SKYRELAY_COMPARE(seed);
  SKYRELAY_COMPARE(area.side_m);
  SKYRELAY_COMPARE(ground_nodes.count);
  SKYRELAY_COMPARE(ground_nodes.positions_m);
  SKYRELAY_COMPARE(ground_nodes.height_m);
  SKYRELAY_COMPARE(ground_nodes.positions_explicit);
  SKYRELAY_COMPARE(base_station.position_m);
  SKYRELAY_COMPARE(uav.altitude_m);
  SKYRELAY_COMPARE(uav.mass_kg);
  SKYRELAY_COMPARE(uav.battery_weight_kg);
  SKYRELAY_COMPARE(uav.max_speed_kmh);
  SKYRELAY_COMPARE(uav.max_accel_mps2);
  SKYRELAY_COMPARE(uav.max_thrust_kg);
  SKYRELAY_COMPARE(uav.battery_wh);
  SKYRELAY_COMPARE(uav.motor.name);
  SKYRELAY_COMPARE(uav.motor.c1_w_per_kg2);
  SKYRELAY_COMPARE(uav.motor.c2_w_per_kg);
  SKYRELAY_COMPARE(uav.motor.c3_w);
  SKYRELAY_COMPARE(uav.motor_auto);
  SKYRELAY_COMPARE(uav.drag_coefficient);
  SKYRELAY_COMPARE(uav.frame_area_m2);
  SKYRELAY_COMPARE(uav.navigation_power_w);
  SKYRELAY_COMPARE(environment.air_density_kgpm3);
  SKYRELAY_COMPARE(environment.wind_speed_mps);
  SKYRELAY_COMPARE(environment.gravity_mps2);
  SKYRELAY_COMPARE(payload.type);
  SKYRELAY_COMPARE(payload.elements);
  SKYRELAY_COMPARE(payload.element_weight_kg);
  SKYRELAY_COMPARE(payload.element_power_w);
  SKYRELAY_COMPARE(payload.controller_power_w);
  SKYRELAY_COMPARE(payload.antennas);
  SKYRELAY_COMPARE(payload.antenna_weight_kg);
  SKYRELAY_COMPARE(payload.transceiver_power_w);
  SKYRELAY_COMPARE(payload.pa_inverse_efficiency);
  SKYRELAY_COMPARE(payload.relay_max_power_dbm);
  SKYRELAY_COMPARE(payload.sic_db);
  SKYRELAY_COMPARE(radio.noise_power_dbm);
  SKYRELAY_COMPARE(radio.bandwidth_hz);
  SKYRELAY_COMPARE(radio.gn_tx_power_dbm);
  SKYRELAY_COMPARE(radio.snr_threshold_db);
  SKYRELAY_COMPARE(radio.wavelength_m);
  SKYRELAY_COMPARE(radio.reference_distance_m);
  SKYRELAY_COMPARE(radio.path_loss_exponent);
  SKYRELAY_COMPARE(radio.gn_antenna_gain_db);
  SKYRELAY_COMPARE(radio.bs_antenna_gain_db);
  SKYRELAY_COMPARE(radio.attitude_aware);
  SKYRELAY_COMPARE(radio.channel);
  SKYRELAY_COMPARE(radio.ris.rows);
  SKYRELAY_COMPARE(radio.ris.spacing_m);
  SKYRELAY_COMPARE(radio.ris.pattern_q);
  SKYRELAY_COMPARE(radio.ris.element_gain_db);
  SKYRELAY_COMPARE(radio.ris.mount_rpy_deg);
  SKYRELAY_COMPARE(radio.ris.phase_tracking);
  SKYRELAY_COMPARE(radio.fdr.pattern);
  SKYRELAY_COMPARE(radio.fdr.pattern_q);
  SKYRELAY_COMPARE(radio.fdr.boresight_body);
  SKYRELAY_COMPARE(radio.a2g.environment);
  SKYRELAY_COMPARE(radio.a2g.rician_k_db);
  SKYRELAY_COMPARE(planner.algorithm);
  SKYRELAY_COMPARE(planner.schedule);
  SKYRELAY_COMPARE(planner.power_model);
  SKYRELAY_COMPARE(planner.slot_s);
  SKYRELAY_COMPARE(planner.energy_reserve_fraction);
  SKYRELAY_COMPARE(planner.outer_iterations);
  SKYRELAY_COMPARE(planner.inner_iterations);
  SKYRELAY_COMPARE(physics.engine);
  SKYRELAY_COMPARE(physics.step_s);
  SKYRELAY_COMPARE(physics.log_rate_hz);
  SKYRELAY_COMPARE(environment.wind_direction_deg);
  SKYRELAY_COMPARE(environment.turbulence);
  SKYRELAY_COMPARE(environment.turbulence_w20_mps);
  SKYRELAY_COMPARE(planner.init);
  SKYRELAY_COMPARE(planner.n_search);
  SKYRELAY_COMPARE(planner.milp_time_limit_s);
  SKYRELAY_COMPARE(planner.milp_relative_gap);
  SKYRELAY_COMPARE(planner.milp_max_nodes);
  SKYRELAY_COMPARE(planner.sca.rate_bound);
  SKYRELAY_COMPARE(planner.sca.relay_power);
  SKYRELAY_COMPARE(planner.attitude_aware);
  SKYRELAY_COMPARE(planner.replan_every_slots);
  SKYRELAY_COMPARE(physics.controller_rate_hz);
  SKYRELAY_COMPARE(physics.motor_time_constant_s);
  SKYRELAY_COMPARE(physics.yaw_moment_coefficient_m);
  SKYRELAY_COMPARE(physics.frame_height_m);
  SKYRELAY_COMPARE(physics.rotor_drag_coefficient_spm);
  SKYRELAY_COMPARE(physics.inflow_model);
  SKYRELAY_COMPARE(physics.rotor_radius_m);
  SKYRELAY_COMPARE(physics.max_reference_accel_mps2);
  SKYRELAY_COMPARE(physics.gain_position_1ps2);
  SKYRELAY_COMPARE(physics.gain_velocity_1ps);
  SKYRELAY_COMPARE(physics.gain_integral_1ps3);
  SKYRELAY_COMPARE(physics.gain_attitude_1ps2);
  SKYRELAY_COMPARE(physics.gain_rate_1ps);
  SKYRELAY_COMPARE(physics.max_tilt_deg);
  SKYRELAY_COMPARE(physics.power);
  SKYRELAY_COMPARE(physics.gains);
  SKYRELAY_COMPARE(physics.landing_speed_mps);
  SKYRELAY_COMPARE(physics.crash_tilt_deg);
  SKYRELAY_COMPARE(mission.takeoff_landing);
  SKYRELAY_COMPARE(mission.climb_speed_mps);
  SKYRELAY_COMPARE(mission.pad_offset_m);
  SKYRELAY_COMPARE(uav.vehicle);
  SKYRELAY_COMPARE(render.enabled);
  SKYRELAY_COMPARE(render.camera);
  SKYRELAY_COMPARE(render.width_px);
  SKYRELAY_COMPARE(render.height_px);
  SKYRELAY_COMPARE(render.fps);
  SKYRELAY_COMPARE(render.speed);
  SKYRELAY_COMPARE(render.video);
#undef SKYRELAY_COMPARE
  return out;
}

constexpr std::size_t kFieldCount = 109;

void expect_same(const Scenario& a, const Scenario& b) {
  const auto differ = differing_fields(a, b);
  EXPECT_TRUE(differ.empty()) << "fields differ: " << testing::PrintToString(differ);
}

void expect_round_trip(const Scenario& s) {
  const std::string text = to_yaml(s);
  SCOPED_TRACE(text);
  Scenario back;
  ASSERT_NO_THROW(back = load_scenario(text, "resolved.yaml"));
  expect_same(back, s);
  EXPECT_EQ(to_yaml(back), text);  // and the text is a fixed point
}

/// A valid scenario in which every field differs from the built-in default, with
/// doubles that need all 17 digits.
Scenario every_field_changed() {
  Scenario s = load_scenario("", "base.yaml");
  s.seed = std::numeric_limits<std::uint64_t>::max();
  s.area.side_m = 1000.0 / 3.0;
  s.ground_nodes.positions_m = {{0.1 + 0.2, -1.0 / 7.0}, {-166.0, 166.66666666666666}, {5e-300, 0}};
  s.ground_nodes.count = 3;
  s.ground_nodes.positions_explicit = true;
  s.ground_nodes.height_m = 1.5;
  s.base_station.position_m = {std::nextafter(1.0, 2.0), -2.0, 14.999999999999998};
  s.uav.altitude_m = 123.456789012345;
  s.uav.mass_kg = 3.3;
  s.uav.battery_weight_kg = 1.4;
  s.uav.max_speed_kmh = 61.9;
  s.uav.max_accel_mps2 = 1.75;
  s.uav.max_thrust_kg = 16.5;
  s.uav.battery_wh = 44.4;
  s.uav.motor = {"custom", 4.5, -46.25, 700.125};
  s.uav.motor_auto = false;
  s.uav.drag_coefficient = 0.0051;
  s.uav.frame_area_m2 = 0.26;
  s.uav.navigation_power_w = 2.0;
  s.environment.air_density_kgpm3 = 1.2;
  s.environment.wind_speed_mps = 0.0;
  s.environment.gravity_mps2 = 9.81;
  s.payload.type = PayloadType::ris;
  s.payload.elements = 1234;
  s.payload.element_weight_kg = 3.5e-3;
  s.payload.element_power_w = 2.5e-6;
  s.payload.controller_power_w = 0.06;
  s.payload.antennas = 7;
  s.payload.antenna_weight_kg = 9e-3;
  s.payload.transceiver_power_w = 1.25;
  s.payload.pa_inverse_efficiency = 2.0;
  s.payload.relay_max_power_dbm = -3.0;
  s.payload.sic_db = -100.0;
  s.radio.noise_power_dbm = -114.0;
  s.radio.bandwidth_hz = 2e6;
  s.radio.gn_tx_power_dbm = 3.0;
  s.radio.snr_threshold_db = 1.0;
  s.radio.wavelength_m = 0.12;
  s.radio.reference_distance_m = 1.1;
  s.radio.path_loss_exponent = 2.2;
  s.radio.gn_antenna_gain_db = 1.0;
  s.radio.bs_antenna_gain_db = -1.0;
  s.radio.attitude_aware = true;
  s.radio.channel = radio::Channel::air_to_ground;
  s.radio.ris.rows = 2;  // divides payload.elements = 1234
  s.radio.ris.spacing_m = 0.011;
  s.radio.ris.pattern_q = 2.5;
  s.radio.ris.element_gain_db = 8.5;
  s.radio.ris.mount_rpy_deg = {170.0, 5.0, -3.0};
  s.radio.ris.phase_tracking = radio::PhaseTracking::step;
  s.radio.fdr.pattern = radio::AntennaPattern::cos_q;
  s.radio.fdr.pattern_q = 1.5;
  s.radio.fdr.boresight_body = {0.1, 0.0, -1.0};
  s.radio.a2g.environment = radio::A2gEnvironment::dense_urban;
  s.radio.a2g.rician_k_db = 7.0;
  s.planner.attitude_aware = true;
  s.planner.replan_every_slots = 15;
  s.planner.algorithm = planner::Algorithm::circle;
  s.planner.schedule = planner::ScheduleKind::benchmark;
  s.planner.power_model = planner::PowerModelKind::kinematic;
  s.planner.slot_s = 0.5;
  s.planner.energy_reserve_fraction = 0.125;
  s.planner.outer_iterations = 5;
  s.planner.inner_iterations = 6;
  s.physics.engine = Engine::kinematic;
  s.physics.step_s = 2e-3;
  s.physics.log_rate_hz = 50.0;
  s.environment.wind_direction_deg = 45.5;
  s.environment.turbulence = true;
  s.environment.turbulence_w20_mps = 5.5;
  s.planner.init = planner::Init::spiral;
  s.planner.n_search = planner::NSearch::exhaustive;
  s.planner.milp_time_limit_s = 2.5;
  s.planner.milp_relative_gap = 0.01;
  s.planner.milp_max_nodes = 7;
  s.planner.sca.rate_bound = planner::RateBound::high_snr;
  s.planner.sca.relay_power = planner::RelayPowerBound::fixed;
  s.physics.controller_rate_hz = 250.0;
  s.physics.motor_time_constant_s = 0.03;
  s.physics.yaw_moment_coefficient_m = 0.02;
  s.physics.frame_height_m = 0.2;
  s.physics.rotor_drag_coefficient_spm = 0.01;
  s.physics.inflow_model = true;
  s.physics.rotor_radius_m = 0.2;
  s.physics.power = PowerSource::table_fit;
  s.physics.gains = GainsMode::manual;
  s.physics.landing_speed_mps = 0.7;
  s.physics.crash_tilt_deg = 70.0;
  s.mission.takeoff_landing = true;
  s.mission.climb_speed_mps = 3.0;
  s.mission.pad_offset_m = 8.0;
  s.uav.vehicle = "zeng2019";
  s.physics.max_reference_accel_mps2 = 3.5;
  s.physics.gain_position_1ps2 = 5.0;
  s.physics.gain_velocity_1ps = 4.0;
  s.physics.gain_integral_1ps3 = 0.25;
  s.physics.gain_attitude_1ps2 = 100.0;
  s.physics.gain_rate_1ps = 15.0;
  s.physics.max_tilt_deg = 45.0;
  s.render.enabled = false;
  s.render.camera = render::CameraKind::top;
  s.render.width_px = 640;
  s.render.height_px = 360;
  s.render.fps = 25.0;
  s.render.speed = 5.0;
  s.render.video = render::VideoFormat::none;
  return s;
}

TEST(ScenarioRoundTrip, RoundTripReproducesScenario) {
  {
    SCOPED_TRACE("built-in defaults");
    expect_round_trip(load_scenario("", "empty.yaml"));
  }
  {
    SCOPED_TRACE("embedded default");
    expect_round_trip(load_default_scenario());
  }
  {
    SCOPED_TRACE("every field changed");
    const Scenario changed = every_field_changed();
    // The round trip would prove nothing for a field left at its default.
    EXPECT_EQ(differing_fields(changed, load_scenario("", "empty.yaml")).size(), kFieldCount);
    expect_round_trip(changed);
  }
  {
    SCOPED_TRACE("named motor, RIS");
    expect_round_trip(
        load_scenario("payload: {type: ris}\nuav: {motor: AT4130_KV230}\n", "t.yaml"));
  }
}

// Found by fuzzing: ground_nodes.count allowed 10^6 GNs, whose resolved YAML (49 MB) could
// not be loaded again from a file (nor, in practice, from a run log's scenario attribute).
TEST(ScenarioRoundTrip, TheLargestScenarioStillLoadsFromAFile) {
  Scenario s = load_scenario("ground_nodes: {count: 10000}\n", "t.yaml");
  s.ground_nodes.positions_explicit = true;  // every position written out, as pinned
  const std::string text = to_yaml(s);
  EXPECT_LT(text.size(), kMaxInputFileBytes / 4);
  expect_round_trip(s);
  EXPECT_THROW(load_scenario("ground_nodes: {count: 10001}\n", "t.yaml"), ScenarioError);
}

TEST(ScenarioRoundTrip, PlacedPositionsStayDerivedFromSeed) {
  const Scenario s = load_scenario("seed: 5\n", "t.yaml");
  const std::string text = to_yaml(s);
  // Written out for the reader, as a comment, so reloading with another seed re-places.
  EXPECT_NE(text.find("  # positions_m:\n  #   - [" +
                      std::string(text.substr(text.find("#   - [") + 7, 3))),
            std::string::npos)
      << text;
  const Scenario reseeded = load_scenario(text, "resolved.yaml", {"seed=6"});
  EXPECT_FALSE(reseeded.ground_nodes.positions_explicit);
  EXPECT_NE(reseeded.ground_nodes.positions_m, s.ground_nodes.positions_m);
  EXPECT_EQ(reseeded.ground_nodes.positions_m,
            load_scenario("seed: 6\n", "t.yaml").ground_nodes.positions_m);
}

TEST(ScenarioRoundTrip, ToYamlWritesEveryKeyInNestedSections) {
  const YAML::Node root = YAML::Load(to_yaml(every_field_changed()));
  const std::vector<std::string> keys = {"profile",
                                         "seed",
                                         "area.side_m",
                                         "ground_nodes.count",
                                         "ground_nodes.positions_m",
                                         "ground_nodes.height_m",
                                         "base_station.position_m",
                                         "uav.altitude_m",
                                         "uav.mass_kg",
                                         "uav.battery_weight_kg",
                                         "uav.max_speed_kmh",
                                         "uav.max_accel_mps2",
                                         "uav.max_thrust_kg",
                                         "uav.battery_wh",
                                         "uav.motor",
                                         "uav.drag_coefficient",
                                         "uav.frame_area_m2",
                                         "uav.navigation_power_w",
                                         "environment.air_density_kgpm3",
                                         "environment.wind_speed_mps",
                                         "environment.gravity_mps2",
                                         "payload.type",
                                         "payload.elements",
                                         "payload.element_weight_kg",
                                         "payload.element_power_w",
                                         "payload.controller_power_w",
                                         "payload.antennas",
                                         "payload.antenna_weight_kg",
                                         "payload.transceiver_power_w",
                                         "payload.pa_inverse_efficiency",
                                         "payload.relay_max_power_dbm",
                                         "payload.sic_db",
                                         "radio.noise_power_dbm",
                                         "radio.bandwidth_hz",
                                         "radio.gn_tx_power_dbm",
                                         "radio.snr_threshold_db",
                                         "radio.wavelength_m",
                                         "radio.reference_distance_m",
                                         "radio.path_loss_exponent",
                                         "radio.gn_antenna_gain_db",
                                         "radio.bs_antenna_gain_db",
                                         "radio.attitude_aware",
                                         "radio.channel",
                                         "radio.ris.rows",
                                         "radio.ris.spacing_m",
                                         "radio.ris.pattern_q",
                                         "radio.ris.element_gain_db",
                                         "radio.ris.mount_rpy_deg",
                                         "radio.ris.phase_tracking",
                                         "radio.fdr.pattern",
                                         "radio.fdr.pattern_q",
                                         "radio.fdr.boresight_body",
                                         "radio.a2g.environment",
                                         "radio.a2g.rician_k_db",
                                         "planner.algorithm",
                                         "planner.schedule",
                                         "planner.power_model",
                                         "planner.slot_s",
                                         "planner.energy_reserve_fraction",
                                         "planner.outer_iterations",
                                         "planner.inner_iterations",
                                         "planner.attitude_aware",
                                         "planner.replan_every_slots",
                                         "physics.engine",
                                         "physics.step_s",
                                         "physics.log_rate_hz",
                                         "environment.wind_direction_deg",
                                         "environment.turbulence",
                                         "environment.turbulence_w20_mps",
                                         "planner.init",
                                         "planner.n_search",
                                         "planner.milp_time_limit_s",
                                         "planner.milp_relative_gap",
                                         "planner.milp_max_nodes",
                                         "planner.sca.rate_bound",
                                         "planner.sca.relay_power",
                                         "physics.controller_rate_hz",
                                         "physics.motor_time_constant_s",
                                         "physics.yaw_moment_coefficient_m",
                                         "physics.frame_height_m",
                                         "physics.rotor_drag_coefficient_spm",
                                         "physics.inflow_model",
                                         "physics.rotor_radius_m",
                                         "physics.max_reference_accel_mps2",
                                         "physics.gain_position_1ps2",
                                         "physics.gain_velocity_1ps",
                                         "physics.gain_integral_1ps3",
                                         "physics.gain_attitude_1ps2",
                                         "physics.gain_rate_1ps",
                                         "physics.max_tilt_deg",
                                         "physics.power",
                                         "physics.gains",
                                         "physics.landing_speed_mps",
                                         "physics.crash_tilt_deg",
                                         "physics.battery_failsafe",
                                         "physics.battery_low_soc",
                                         "physics.battery_critical_soc",
                                         "physics.battery_emergency_soc",
                                         "mission.takeoff_landing",
                                         "mission.climb_speed_mps",
                                         "mission.pad_offset_m",
                                         "uav.vehicle",
                                         "render.enabled",
                                         "render.camera",
                                         "render.width_px",
                                         "render.height_px",
                                         "render.fps",
                                         "render.speed",
                                         "render.video"};
  // Leaves of nested sections (radio.ris.rows) count one each; lists are values.
  const std::function<std::size_t(const YAML::Node&)> count_leaves = [&](const YAML::Node& n) {
    if (!n.IsMap()) return std::size_t{1};
    std::size_t c = 0;
    for (const auto& kv : n) {
      const bool motor_map = kv.first.Scalar() == "motor";
      c += motor_map ? 1 : count_leaves(kv.second);
    }
    return c;
  };
  std::size_t leaves = 0;
  for (const auto& section : root) leaves += count_leaves(section.second);
  EXPECT_EQ(leaves, keys.size());
  const std::function<YAML::Node(const YAML::Node&, const std::string&)> find =
      [&](const YAML::Node& n, const std::string& key) {
        const auto dot = key.find('.');
        if (dot == std::string::npos) return YAML::Node(n[key]);
        return find(n[key.substr(0, dot)], key.substr(dot + 1));
      };
  for (const auto& key : keys) {
    const YAML::Node node = find(root, key);
    EXPECT_TRUE(node.IsDefined() && !node.IsNull()) << key;
  }
  ASSERT_EQ(root["ground_nodes"]["positions_m"].size(), 3u);
  EXPECT_EQ(root["ground_nodes"]["positions_m"][1][1].as<double>(), 166.66666666666666);
  EXPECT_EQ(root["uav"]["motor"]["c2_w_per_kg"].as<double>(), -46.25);
}

TEST(ScenarioRoundTrip, MotorWrittenAsNameMapOrAuto) {
  // The motor's line, and the comment line above it (where a long doc goes).
  const auto motor_lines = [](const std::string& yaml) {
    const std::string text = to_yaml(load_scenario(yaml, "t.yaml"));
    const auto at = text.find("\n  motor: ");
    const auto above = text.rfind('\n', at - 1);
    return text.substr(above + 1, text.find('\n', at + 1) - above - 1);
  };
  const std::string named = motor_lines("uav: {motor: MN505S_KV320}\n");
  EXPECT_NE(named.find("\n  motor: MN505S_KV320"), std::string::npos) << named;
  const std::string custom =
      motor_lines("uav: {motor: {c1_w_per_kg2: 1, c2_w_per_kg: 2, c3_w: 3.5}}\n");
  EXPECT_NE(custom.find("\n  motor: {c1_w_per_kg2: 1, c2_w_per_kg: 2, c3_w: 3.5}"),
            std::string::npos)
      << custom;
  // `auto` stays auto (reloading with another payload re-picks), the choice is shown.
  const std::string automatic = motor_lines("");
  EXPECT_NE(automatic.find("\n  motor: auto"), std::string::npos) << automatic;
  EXPECT_NE(automatic.find("resolved: AT4130_KV230"), std::string::npos) << automatic;
}

TEST(ScenarioRoundTrip, APaperProfileScenarioReloadsToItself) {
  const Scenario a = load_scenario("profile: paper\nplanner: {energy_reserve_fraction: 0.1}\n", "p.yaml");
  const Scenario b = load_scenario(to_yaml(a), "again.yaml");
  EXPECT_EQ(to_yaml(b), to_yaml(a));
  EXPECT_EQ(b.profile, Profile::paper);
  EXPECT_TRUE(std::isinf(b.uav.max_accel_mps2));
  EXPECT_EQ(b.planner.energy_reserve_fraction, 0.1);
}

TEST(ScenarioRoundTrip, ToYamlStartsWithAComment) {
  const std::string text = to_yaml(load_default_scenario());
  EXPECT_EQ(text.rfind("# skyrelay scenario, fully resolved", 0), 0u);
}

}  // namespace
}  // namespace skyrelay::scenarios
