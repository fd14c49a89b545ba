// Reading scenario files: defaults, keys, types, overrides, error messages.

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios {
namespace {

/// The message of the ScenarioError that loading throws; fails the test if none.
std::string error_of(const std::string& yaml, const std::vector<std::string>& overrides = {},
                     const std::string& source = "test.yaml") {
  try {
    load_scenario(yaml, source, overrides);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ScenarioError for:\n" << yaml;
  return {};
}

TEST(ScenarioLoader, DefaultsMatchPaperTables) {
  const Scenario s = load_scenario("", "empty.yaml");
  // Table I.
  EXPECT_EQ(s.uav.mass_kg, 3.25);
  EXPECT_EQ(s.payload.element_weight_kg, 3.43e-3);
  EXPECT_EQ(s.payload.antenna_weight_kg, 8e-3);
  EXPECT_EQ(s.uav.battery_weight_kg, 1.35);
  EXPECT_EQ(s.uav.battery_wh, 45.0);
  EXPECT_EQ(s.payload.element_power_w, 2e-6);
  EXPECT_EQ(s.payload.controller_power_w, 50e-3);
  EXPECT_EQ(s.payload.pa_inverse_efficiency, 1.875);
  EXPECT_EQ(s.payload.transceiver_power_w, 1.5);
  EXPECT_EQ(s.uav.max_thrust_kg, 17.0);
  EXPECT_EQ(s.uav.max_speed_kmh, 62.0);
  EXPECT_EQ(s.environment.air_density_kgpm3, 1.225);
  EXPECT_EQ(s.environment.wind_speed_mps, 2.5);
  EXPECT_EQ(s.uav.drag_coefficient, 0.005);
  EXPECT_EQ(s.uav.frame_area_m2, 0.5 * 0.5);
  EXPECT_EQ(s.environment.gravity_mps2, 9.8);
  // The FDR flies on the AT4130 KV230 (Sec. V).
  EXPECT_TRUE(s.uav.motor_auto);
  EXPECT_EQ(s.uav.motor.name, "AT4130_KV230");
  EXPECT_EQ(s.uav.motor.c1_w_per_kg2, 10.5);
  EXPECT_EQ(s.uav.motor.c2_w_per_kg, -46.0);
  EXPECT_EQ(s.uav.motor.c3_w, 744.0);
  // Table II.
  EXPECT_EQ(s.uav.altitude_m, 100.0);
  EXPECT_EQ(s.base_station.position_m, Eigen::Vector3d(0.0, 0.0, 15.0));
  EXPECT_EQ(s.ground_nodes.count, 10);
  EXPECT_EQ(s.ground_nodes.positions_m.size(), 10u);
  EXPECT_FALSE(s.ground_nodes.positions_explicit);
  EXPECT_EQ(s.payload.relay_max_power_dbm, 0.0);
  EXPECT_EQ(s.planner.slot_s, 1.0);
  EXPECT_EQ(s.radio.reference_distance_m, 1.0);
  EXPECT_EQ(s.radio.bandwidth_hz, 1e6);
  EXPECT_EQ(s.radio.gn_tx_power_dbm, 0.0);
  EXPECT_EQ(s.radio.noise_power_dbm, -84.0);  // Fig. 5's "-114 dB" read as dBW (MODEL_NOTES)
  EXPECT_EQ(s.radio.gn_antenna_gain_db, 0.0);
  EXPECT_EQ(s.radio.bs_antenna_gain_db, 0.0);
  EXPECT_EQ(s.radio.wavelength_m, 0.125);
  EXPECT_EQ(s.payload.sic_db, -90.0);
  EXPECT_EQ(s.planner.outer_iterations, 20);
  EXPECT_EQ(s.planner.inner_iterations, 20);
  // Sec. V and MODEL_NOTES.
  EXPECT_EQ(s.area.side_m, 750.0);
  EXPECT_EQ(s.payload.type, PayloadType::fdr);
  EXPECT_EQ(s.payload.antennas, 12);
  EXPECT_EQ(s.radio.path_loss_exponent, 2.0);
  EXPECT_EQ(s.radio.snr_threshold_db, 0.0);
}

TEST(ScenarioLoader, FileValuesOverrideDefaults) {
  const Scenario s = load_scenario(
      "uav:\n  mass_kg: 4.5\n  battery_wh: 60\npayload:\n  type: ris\n  elements: 1350\n"
      "planner:\n  algorithm: circle\n",
      "t.yaml");
  EXPECT_EQ(s.uav.mass_kg, 4.5);
  EXPECT_EQ(s.uav.battery_wh, 60.0);
  EXPECT_EQ(s.payload.type, PayloadType::ris);
  EXPECT_EQ(s.payload.elements, 1350);
  EXPECT_EQ(s.planner.algorithm, planner::Algorithm::circle);
  EXPECT_EQ(s.uav.max_thrust_kg, 17.0);  // untouched keys keep their defaults
}

TEST(ScenarioLoader, MotorAutoFollowsPayloadAndNamesOrMapsSelectOne) {
  const Scenario ris = load_scenario("payload: {type: ris}\n", "t.yaml");
  EXPECT_EQ(ris.uav.motor.name, "MN505S_KV320");
  EXPECT_EQ(ris.uav.motor.c1_w_per_kg2, 4.0);
  EXPECT_EQ(ris.uav.motor.c2_w_per_kg, 86.0);
  EXPECT_EQ(ris.uav.motor.c3_w, -21.2);

  const Scenario named = load_scenario("uav: {motor: MN505S_KV320}\n", "t.yaml");
  EXPECT_FALSE(named.uav.motor_auto);
  EXPECT_EQ(named.uav.motor.name, "MN505S_KV320");

  const Scenario custom =
      load_scenario("uav:\n  motor: {c1_w_per_kg2: 5, c2_w_per_kg: 60, c3_w: 10}\n", "t.yaml");
  EXPECT_FALSE(custom.uav.motor_auto);
  EXPECT_EQ(custom.uav.motor.name, "custom");
  EXPECT_EQ(custom.uav.motor.c1_w_per_kg2, 5.0);
  EXPECT_EQ(custom.uav.motor.c2_w_per_kg, 60.0);
  EXPECT_EQ(custom.uav.motor.c3_w, 10.0);

  EXPECT_NE(error_of("uav:\n  motor: AT4130\n").find("did you mean `AT4130_KV230`?"),
            std::string::npos);
  const std::string missing = error_of("uav:\n  motor: {c1_w_per_kg2: 5, c2_w_per_kg: 60}\n");
  EXPECT_NE(missing.find("test.yaml:2: uav.motor:"), std::string::npos) << missing;
  EXPECT_NE(missing.find("c3_w"), std::string::npos) << missing;
  const std::string typo =
      error_of("uav:\n  motor:\n    c1_w_per_kg2: 5\n    c2_w_per_kg: 6\n    c3: 1\n");
  EXPECT_NE(typo.find("test.yaml:5: uav.motor.c3: unknown motor coefficient"), std::string::npos)
      << typo;
  EXPECT_NE(typo.find("did you mean `c3_w`?"), std::string::npos) << typo;
}

// Every number of a scenario has a finite range, enforced at load and stated in the message:
// each numeric key of the resolved default (and each component of a point) is refused at
// +-1e300 with the key named and its range given.
TEST(ScenarioLoader, EveryNumericKeyHasAFiniteRangeGivenInItsMessage) {
  const YAML::Node root = YAML::Load(to_yaml(load_default_scenario()));
  std::vector<std::pair<std::string, YAML::Node>> leaves;
  const std::function<void(const YAML::Node&, const std::string&)> walk =
      [&](const YAML::Node& n, const std::string& prefix) {
        for (const auto& kv : n) {
          const std::string key =
              prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
          if (kv.second.IsMap() && key != "uav.motor") {
            walk(kv.second, key);
          } else {
            leaves.emplace_back(key, kv.second);
          }
        }
      };
  walk(root, "");
  const auto is_number = [](const YAML::Node& n) {
    if (!n.IsScalar()) return false;
    char* end = nullptr;
    std::strtod(n.Scalar().c_str(), &end);
    return !n.Scalar().empty() && *end == '\0';
  };
  int numeric = 0;
  for (const auto& [key, node] : leaves) {
    if (key == "seed") continue;  // a 64-bit seed: every value is valid
    std::vector<std::string> hostile;
    if (is_number(node)) {
      hostile = {key + "=1e300", key + "=-1e300"};
    } else if (node.IsSequence() && node.size() == 3 && is_number(node[0])) {
      hostile = {key + "=[1e300, 0, 0]", key + "=[0, -1e300, 0]"};
    } else {
      continue;  // choices, booleans, the GN list (checked against the area)
    }
    ++numeric;
    for (const auto& set : hostile) {
      try {
        (void)load_default_scenario({set});
        ADD_FAILURE() << set << " was accepted";
      } catch (const ScenarioError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(key), std::string::npos) << set << ": " << what;
        const bool states_range =
            what.find(" in [") != std::string::npos || what.find(" in (") != std::string::npos;
        EXPECT_TRUE(states_range) << set << ": " << what;
      }
    }
  }
  EXPECT_GE(numeric, 70);  // the schema's numbers and points, not a handful
}

TEST(ScenarioLoader, ErrorNamesFileLineAndKey) {
  const std::string e = error_of("seed: 3\nuav:\n  mass_kg: -1\n", {}, "fig5.yaml");
  EXPECT_EQ(e, "fig5.yaml:3: uav.mass_kg: expected a number in (0, 1000], got -1");
}

TEST(ScenarioLoader, UnknownKeySuggestsNearestKey) {
  EXPECT_EQ(error_of("uav:\n  battery_kwh: 0.045\n"),
            "test.yaml:2: uav.battery_kwh: unknown key; did you mean `uav.battery_wh`?");
  // A key in the wrong section: found by its last component.
  EXPECT_EQ(error_of("mass_kg: 3\n"),
            "test.yaml:1: mass_kg: unknown key; did you mean `uav.mass_kg`?");
  EXPECT_EQ(error_of("radio:\n  altitude_m: 90\n"),
            "test.yaml:2: radio.altitude_m: unknown key; did you mean `uav.altitude_m`?");
  // A misspelt section.
  EXPECT_EQ(error_of("uva:\n  mass_kg: 3\n"), "test.yaml:1: uva: unknown key; did you mean `uav`?");
  // Nothing close: list what the section has.
  const std::string far = error_of("physics:\n  zzzzzzzzzzzz: 1\n");
  EXPECT_NE(far.find("test.yaml:2: physics.zzzzzzzzzzzz: unknown key; known in physics: engine, "
                     "step_s, log_rate_hz"),
            std::string::npos)
      << far;
}

TEST(ScenarioLoader, RejectsWrongTypes) {
  EXPECT_EQ(error_of("uav:\n  mass_kg: heavy\n"),
            "test.yaml:2: uav.mass_kg: expected a number in (0, 1000], got heavy");
  // Quoted: a string in YAML, even if it looks like a number.
  EXPECT_EQ(error_of("uav:\n  mass_kg: \"3\"\n"),
            "test.yaml:2: uav.mass_kg: expected a number in (0, 1000], got the string \"3\"");
  EXPECT_EQ(error_of("payload:\n  antennas: 12.5\n"),
            "test.yaml:2: payload.antennas: expected an integer in [0, 10000], got 12.5");
  EXPECT_EQ(error_of("ground_nodes:\n  count: 1e1\n"),
            "test.yaml:2: ground_nodes.count: expected an integer in [1, 10000], got 1e1");
  EXPECT_EQ(error_of("seed: -1\n"),
            "test.yaml:1: seed: expected an integer in [0, 2^64 - 1], got -1");
  EXPECT_EQ(error_of("base_station:\n  position_m: [0, 15]\n"),
            "test.yaml:2: base_station.position_m: expected [x, y, z] (3 numbers in [-1e+05, "
            "1e+05]), got a list of 2 items");
  EXPECT_EQ(
      error_of("ground_nodes:\n  positions_m: [[1, 2], [3, 4, 5]]\n"),
      "test.yaml:2: ground_nodes.positions_m[1]: expected [x, y] (2 numbers), got a list of 3 "
      "items");
  EXPECT_EQ(error_of("uav:\n  mass_kg:\n"),
            "test.yaml:2: uav.mass_kg: expected a number in (0, 1000], got nothing (null)");
  EXPECT_EQ(error_of("uav:\n  mass_kg: .inf\n"),
            "test.yaml:2: uav.mass_kg: expected a number in (0, 1000], got .inf");
  EXPECT_EQ(error_of("uav:\n  mass_kg: [3]\n"),
            "test.yaml:2: uav.mass_kg: expected a number in (0, 1000], got a list of 1 item");
  EXPECT_EQ(error_of("uav: 3\n"),
            "test.yaml:1: uav: expected a map of keys (altitude_m, mass_kg, battery_weight_kg, "
            "max_speed_kmh, max_accel_mps2, max_thrust_kg, battery_wh, motor, drag_coefficient, "
            "frame_area_m2, "
            "navigation_power_w, vehicle), got 3");
  EXPECT_NE(error_of("- 1\n- 2\n")
                .find("test.yaml:1: (top level): expected a map of keys (profile, seed, "
                      "area, ground_nodes"),
            std::string::npos);
}

TEST(ScenarioLoader, ReplanEverySlotsIsOffByDefaultAndRangeChecked) {
  EXPECT_EQ(load_default_scenario({}).planner.replan_every_slots, 0);
  EXPECT_EQ(load_default_scenario({"planner.replan_every_slots=20"}).planner.replan_every_slots,
            20);
  EXPECT_EQ(error_of("planner:\n  replan_every_slots: -1\n"),
            "test.yaml:2: planner.replan_every_slots: expected an integer in [0, 1000000], got -1");
  EXPECT_EQ(error_of("planner:\n  replan_every_slots: 2.5\n"),
            "test.yaml:2: planner.replan_every_slots: expected an integer in [0, 1000000], got "
            "2.5");
}

TEST(ScenarioLoader, RejectsUnknownEnumListingAllowed) {
  EXPECT_EQ(error_of("planner:\n  algorithm: circel\n"),
            "test.yaml:2: planner.algorithm: expected one of hover|circle|rhombus|spiral|alg1, got "
            "circel; did you mean `circle`?");
  EXPECT_EQ(error_of("payload:\n  type: relay\n"),
            "test.yaml:2: payload.type: expected one of ris|fdr, got relay");
  EXPECT_NE(error_of("planner:\n  schedule: greedy\n").find("expected one of benchmark|optimal"),
            std::string::npos);
  EXPECT_NE(
      error_of("planner:\n  power_model: bemt\n").find("expected one of paper|kinematic|zeng"),
      std::string::npos);
  EXPECT_NE(error_of("physics:\n  engine: ode\n").find("expected one of kinematic|bullet"),
            std::string::npos);
}

TEST(ScenarioLoader, SyntaxErrorNamesFileAndLine) {
  const std::string e =
      error_of("seed: 1\nuav:\n  mass_kg: [1, 2\n  max_speed_kmh: 3\n", {}, "broken.yaml");
  EXPECT_EQ(e.rfind("broken.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
  EXPECT_NE(error_of("seed: 1\n---\nseed: 2\n").find("expected one YAML document, got 2"),
            std::string::npos);
}

// Found by fuzzing: on a token that no YAML document consumes, yaml-cpp 0.7's LoadAll loops
// for ever and exhausts memory (yaml-cpp issue 1040). The loader refuses it first.
TEST(ScenarioLoader, ATokenNoDocumentConsumesIsASyntaxErrorNotAHang) {
  EXPECT_EQ(error_of(","), "test.yaml:1: YAML syntax error: unexpected ',' (column 1)");
  EXPECT_EQ(error_of(",seed: 7\nuav: {mass_kg: 3}\n"),
            "test.yaml:1: YAML syntax error: unexpected ',' (column 1)");
  // Empty documents still make progress: not mistaken for the loop.
  EXPECT_NO_THROW(load_scenario("---\n", "test.yaml"));
}

// Found by fuzzing: the did-you-mean search cost the key's length times every known name's,
// so one unknown key of a million characters took seconds; it is now bounded by the limit.
TEST(ScenarioLoader, AHugeUnknownKeyIsRefusedQuickly) {
  const auto start = std::chrono::steady_clock::now();
  const std::string e = error_of("? " + std::string(1'000'000, 'x') + "\n: 1\n");
  EXPECT_NE(e.find(": unknown key; known at the top level: profile, seed, area"), std::string::npos)
      << e.substr(0, 200);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  // Suggestions are unchanged.
  EXPECT_EQ(error_of("uav:\n  batery_wh: 2\n"),
            "test.yaml:2: uav.batery_wh: unknown key; did you mean `uav.battery_wh`?");
}

TEST(ScenarioLoader, DuplicateKeyIsAnError) {
  EXPECT_EQ(error_of("uav:\n  mass_kg: 3\n  mass_kg: 4\n"),
            "test.yaml:3: uav.mass_kg: duplicate key (first at line 2)");
  // A dotted key in a file means the same as the nested one, so it duplicates it too.
  EXPECT_EQ(load_scenario("uav.mass_kg: 4\n", "t.yaml").uav.mass_kg, 4.0);
  EXPECT_EQ(error_of("uav:\n  mass_kg: 3\nuav.mass_kg: 4\n"),
            "test.yaml:3: uav.mass_kg: duplicate key (first at line 2)");
}

TEST(ScenarioLoader, ReportsEveryErrorOnItsOwnLine) {
  const std::string e =
      error_of("uav:\n  mass_kg: x\n  max_thrust_kg: y\nradio:\n  bandwidth: 1\n");
  EXPECT_EQ(e,
            "test.yaml:2: uav.mass_kg: expected a number in (0, 1000], got x\n"
            "test.yaml:3: uav.max_thrust_kg: expected a number in (0, 10000], got y\n"
            "test.yaml:5: radio.bandwidth: unknown key; did you mean `radio.bandwidth_hz`?");
}

TEST(ScenarioLoader, SetOverrideParsesYamlValue) {
  const Scenario s =
      load_scenario("uav:\n  mass_kg: 4\n", "t.yaml",
                    {"ground_nodes.positions_m=[[1,2],[3,4]]", "uav.mass_kg=5", "payload.type=ris",
                     "uav.motor={c1_w_per_kg2: 1, c2_w_per_kg: "
                     "2, c3_w: 3}",
                     "radio={noise_power_dbm: -90}"});
  ASSERT_EQ(s.ground_nodes.positions_m.size(), 2u);
  EXPECT_EQ(s.ground_nodes.positions_m[0], Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(s.ground_nodes.positions_m[1], Eigen::Vector2d(3.0, 4.0));
  EXPECT_EQ(s.ground_nodes.count, 2);
  EXPECT_TRUE(s.ground_nodes.positions_explicit);
  EXPECT_EQ(s.uav.mass_kg, 5.0);  // --set wins over the file
  EXPECT_EQ(s.payload.type, PayloadType::ris);
  EXPECT_EQ(s.uav.motor.name, "custom");
  EXPECT_EQ(s.uav.motor.c3_w, 3.0);
  EXPECT_EQ(s.radio.noise_power_dbm, -90.0);  // a whole section as a map
  // Later --set wins over earlier.
  EXPECT_EQ(load_scenario("", "t.yaml", {"seed=3", "seed=4"}).seed, 4u);
}

TEST(ScenarioLoader, SetOverrideErrorsNameSetAndKey) {
  EXPECT_EQ(error_of("", {"uav.mass_kg=-2"}),
            "--set: uav.mass_kg: expected a number in (0, 1000], got -2");
  EXPECT_EQ(error_of("", {"uav.mass_kg=abc"}),
            "--set: uav.mass_kg: expected a number in (0, 1000], got abc");
  EXPECT_EQ(error_of("", {"uav.battery_kwh=1"}),
            "--set: uav.battery_kwh: unknown key; did you mean `uav.battery_wh`?");
  EXPECT_EQ(error_of("", {"uav.mass_kg"}), "--set: expected dotted.key=value, got 'uav.mass_kg'");
  EXPECT_NE(error_of("", {"ground_nodes.positions_m=[[1,2]"})
                .find("--set: ground_nodes.positions_m: cannot parse '[[1,2]' as YAML"),
            std::string::npos);
  EXPECT_EQ(error_of("", {"uav.mass_kg="}),
            "--set: uav.mass_kg: expected a number in (0, 1000], got nothing (null)");
}

TEST(ScenarioLoader, ExplicitPositionsReplacePlacementAndSetCount) {
  const Scenario s = load_scenario(
      "ground_nodes:\n  positions_m:\n    - [10, -20]\n    - [0, 0]\n    - [-375, 375]\n",
      "t.yaml");
  EXPECT_EQ(s.ground_nodes.count, 3);
  EXPECT_TRUE(s.ground_nodes.positions_explicit);
  ASSERT_EQ(s.ground_nodes.positions_m.size(), 3u);
  EXPECT_EQ(s.ground_nodes.positions_m[0], Eigen::Vector2d(10.0, -20.0));
  EXPECT_EQ(s.ground_nodes.positions_m[2], Eigen::Vector2d(-375.0, 375.0));  // edge is inside

  // With count given too, they must agree.
  const Scenario agree =
      load_scenario("ground_nodes:\n  count: 2\n  positions_m: [[1, 2], [3, 4]]\n", "t.yaml");
  EXPECT_EQ(agree.ground_nodes.count, 2);
  EXPECT_EQ(error_of("ground_nodes:\n  count: 3\n  positions_m: [[1, 2], [3, 4]]\n"),
            "test.yaml:3: ground_nodes.positions_m: expected 3 positions to match "
            "ground_nodes.count (test.yaml:2), got 2; leave out ground_nodes.count to let it "
            "follow the list");
  EXPECT_EQ(error_of("ground_nodes:\n  positions_m: []\n"),
            "test.yaml:2: ground_nodes.positions_m: expected at least 1 [x, y] position, got []");
}

TEST(ScenarioLoader, ErrorsCarrySourceLineAndKeyOfEveryIssue) {
  try {
    load_scenario("uav:\n  mass_kg: -1\n  battery_wh: -2\n", "f.yaml", {"uav.max_speed_kmh=-5"});
    FAIL() << "no ScenarioError";
  } catch (const ScenarioError& e) {
    const auto& issues = e.issues();
    ASSERT_EQ(issues.size(), 3u) << e.what();
    std::string joined;
    for (const auto& i : issues) joined += (joined.empty() ? "" : "\n") + format_issue(i);
    EXPECT_EQ(joined, e.what());
    bool file_issue = false, set_issue = false;
    for (const auto& i : issues) {
      if (i.key == "uav.mass_kg") {
        file_issue = true;
        EXPECT_EQ(i.source, "f.yaml");
        EXPECT_EQ(i.line, 2);
      }
      if (i.key == "uav.max_speed_kmh") {
        set_issue = true;
        EXPECT_EQ(i.source, "--set");
        EXPECT_EQ(i.line, 0);
      }
    }
    EXPECT_TRUE(file_issue && set_issue) << e.what();
  }
  // Text-only errors (raised outside the loader) have no issues.
  EXPECT_TRUE(ScenarioError("physics.step_s: expected ...").issues().empty());
}

TEST(ScenarioLoader, UnreadableFileNamesPath) {
  const std::string path = "/nonexistent-dir/skyrelay/no-such-scenario.yaml";
  try {
    load_scenario_file(path);
    FAIL() << "no ScenarioError";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": cannot read", 0), 0u) << what;
  }
  const std::string dir = std::filesystem::temp_directory_path().string();
  try {
    load_scenario_file(dir);
    FAIL() << "no ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": cannot read: is a directory");
  }
  // A device would be read for ever, a huge file into memory: both refused before reading.
  try {
    load_scenario_file("/dev/zero");
    FAIL() << "no ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  const std::string big = dir + "/skyrelay_big_scenario.yaml";
  {
    std::ofstream f(big);
    f << "seed: 1\n" << std::string(kMaxInputFileBytes, '#') << "\n";
  }
  try {
    load_scenario_file(big);
    FAIL() << "no ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 4 MiB"), std::string::npos) << e.what();
  }
  std::filesystem::remove(big);
}

TEST(ScenarioLoader, LoadScenarioFileNamesTheFileInErrors) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("skyrelay_scenario_test_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(path);
    out << "uav:\n  altitude_m: 120\n";
  }
  EXPECT_EQ(load_scenario_file(path.string()).uav.altitude_m, 120.0);
  EXPECT_EQ(load_scenario_file(path.string(), {"uav.altitude_m=130"}).uav.altitude_m, 130.0);
  {
    std::ofstream out(path);
    out << "uav:\n  altitude_m: -5\n";
  }
  try {
    load_scenario_file(path.string());
    ADD_FAILURE() << "no ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()),
              path.string() + ":2: uav.altitude_m: expected a number in (0, 10000], got -5");
  }
  std::filesystem::remove(path);
}

TEST(ScenarioLoader, ThePaperProfileSetsEveryAssumptionOfThePaperAndGivenKeysStillWin) {
  const Scenario vehicle = load_scenario("", "v.yaml");
  EXPECT_EQ(vehicle.profile, Profile::vehicle);
  EXPECT_EQ(vehicle.planner.power_model, planner::PowerModelKind::physics);
  EXPECT_EQ(vehicle.physics.power, PowerSource::bemt);
  EXPECT_GT(vehicle.planner.energy_reserve_fraction, 0.0);
  EXPECT_FALSE(std::isinf(vehicle.uav.max_accel_mps2));
  for (const auto& [yaml, sets] :
       std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"profile: paper\n", {}}, {"", {"profile=paper"}}, {"uav: {battery_wh: 30}\nprofile: paper\n", {}}}) {
    const Scenario p = load_scenario(yaml, "p.yaml", sets);
    EXPECT_EQ(p.profile, Profile::paper) << yaml;
    EXPECT_EQ(p.planner.power_model, planner::PowerModelKind::paper) << yaml;
    EXPECT_EQ(p.physics.power, PowerSource::table_fit) << yaml;
    EXPECT_EQ(p.planner.energy_reserve_fraction, 0.0) << yaml;
    EXPECT_TRUE(std::isinf(p.uav.max_accel_mps2)) << yaml;
    EXPECT_FALSE(p.mission.takeoff_landing) << yaml;
  }
  // A key given in the file wins over the profile, wherever it stands.
  const Scenario given =
      load_scenario("planner: {power_model: zeng}\nprofile: paper\n", "p.yaml", {"uav.max_accel_mps2=1.5"});
  EXPECT_EQ(given.planner.power_model, planner::PowerModelKind::zeng);
  EXPECT_EQ(given.uav.max_accel_mps2, 1.5);
  EXPECT_EQ(given.physics.power, PowerSource::table_fit);
  EXPECT_NE(error_of("profile: papers\n").find("did you mean `paper`"), std::string::npos);
}

}  // namespace
}  // namespace skyrelay::scenarios
