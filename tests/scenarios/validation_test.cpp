// Physically impossible scenarios are rejected, with the reason and where it was set.

#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios {
namespace {

std::string error_of(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  try {
    load_scenario(yaml, "test.yaml", overrides);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ScenarioError for:\n" << yaml;
  return {};
}

bool loads(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  try {
    load_scenario(yaml, "test.yaml", overrides);
    return true;
  } catch (const ScenarioError& e) {
    ADD_FAILURE() << e.what();
    return false;
  }
}

struct BadValue {
  std::string key;
  std::string value;
  std::string expected;
};

// Readable test names in ctest (instead of the struct's bytes).
void PrintTo(const BadValue& v, std::ostream* os) {
  *os << v.key << "=" << v.value;
}

class RejectsImpossibleValue : public testing::TestWithParam<BadValue> {};

TEST_P(RejectsImpossibleValue, NamesKeyExpectedAndGot) {
  const BadValue& p = GetParam();
  EXPECT_EQ(error_of("", {p.key + "=" + p.value}),
            "--set: " + p.key + ": expected " + p.expected + ", got " + p.value);
}

INSTANTIATE_TEST_SUITE_P(
    NonPositiveOrNegative, RejectsImpossibleValue,
    testing::Values(BadValue{"uav.mass_kg", "0", "a number in (0, 1000]"},
                    BadValue{"uav.frame_area_m2", "0", "a number in (0, 100]"},
                    BadValue{"area.side_m", "-750", "a number in (0, 1e+05]"},
                    BadValue{"radio.bandwidth_hz", "0", "a number in (0, 1e+12]"},
                    BadValue{"planner.slot_s", "0", "a number in (0, 3600]"},
                    BadValue{"physics.step_s", "-0.001", "a number in [1e-05, 10]"},
                    BadValue{"physics.log_rate_hz", "0", "a number in (0, 1e+05]"},
                    BadValue{"environment.wind_speed_mps", "-1", "a number in [0, 100]"},
                    BadValue{"environment.air_density_kgpm3", "0", "a number in (0, 10]"},
                    BadValue{"uav.battery_wh", "0", "a number in (0, 10000]"},
                    BadValue{"uav.max_thrust_kg", "-17", "a number in (0, 10000]"},
                    BadValue{"uav.max_speed_kmh", "0", "a number in (0, 1000]"},
                    BadValue{"radio.wavelength_m", "0", "a number in [1e-04, 1000]"},
                    BadValue{"payload.pa_inverse_efficiency", "0.5", "a number in [1, 1000]"},
                    BadValue{"payload.sic_db", "3", "a number in [-300, 0]"},
                    BadValue{"ground_nodes.count", "0", "an integer in [1, 10000]"},
                    BadValue{"ground_nodes.height_m", "-1", "a number in [0, 10000]"},
                    BadValue{"planner.outer_iterations", "0", "an integer in [1, 10000]"}),
    [](const testing::TestParamInfo<BadValue>& param_info) {
      std::string name = param_info.param.key;
      for (char& c : name) c = c == '.' ? '_' : c;
      return name;
    });

// Work that grows with the input is bounded at load, before any of it, and the message states
// the bound (scenario.hpp WorkLimits); the paper's settings are far inside every bound.
TEST(ScenarioValidation, WorkThatWouldRunForHoursIsRefusedAtLoadStatingTheLimit) {
  const auto refused = [](const std::vector<std::string>& sets, const std::string& key,
                          const std::string& limit) {
    const std::string e = error_of("", sets);
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_NE(e.find(limit), std::string::npos) << e;
  };
  refused({"planner.slot_s=0.001"}, "planner.slot_s", "at most 100000 slots");
  refused({"ground_nodes.count=10000", "uav.battery_wh=1000"}, "ground_nodes.count",
          "<= 2e+07 links");
  refused({"uav.battery_wh=10000", "physics.step_s=1e-5"}, "physics.step_s",
          "at most 1e+08 physics steps");
  refused({"uav.battery_wh=10000", "physics.log_rate_hz=1000"}, "physics.log_rate_hz",
          "at most 5e+06 logged samples");
  // Long, but within every bound (the vehicle's own power hovers 10 kWh for about 10 h).
  EXPECT_TRUE(loads("", {"uav.battery_wh=4000"}));
}

TEST(ScenarioValidation, RejectsTooManyRisElements) {
  EXPECT_TRUE(loads("payload: {type: ris, elements: 1600}\n"));
  EXPECT_EQ(error_of("payload:\n  type: ris\n  elements: 1601\n"),
            "test.yaml:3: payload.elements: expected 1 to 1600 RIS elements (max_ris_elements: "
            "lambda/10 x lambda/10 elements on uav.frame_area_m2 = 0.25 at radio.wavelength_m = "
            "0.125), got payload.elements = 1601");
  EXPECT_NE(error_of("payload: {type: ris, elements: 0}\n").find("expected 1 to 1600"),
            std::string::npos);
  // The limit follows the frame: a smaller frame holds fewer elements. The default
  // element count was not written, so the error points at the line that made it too many.
  EXPECT_EQ(error_of("payload:\n  type: ris\nuav:\n  frame_area_m2: 0.09\n"),
            "test.yaml:4: uav.frame_area_m2: expected 1 to 576 RIS elements (max_ris_elements: "
            "lambda/10 x lambda/10 elements on uav.frame_area_m2 = 0.09 at radio.wavelength_m = "
            "0.125), got payload.elements = 1400");
  // An FDR ignores the RIS element count.
  EXPECT_TRUE(loads("payload: {type: fdr, elements: 5000}\n"));
}

TEST(ScenarioValidation, RejectsTooManyOrTooFewFdrAntennas) {
  EXPECT_TRUE(loads("payload: {antennas: 2}\n"));
  EXPECT_EQ(error_of("", {"payload.antennas=13"}),
            "--set: payload.antennas: expected 2 (one to transmit, one to receive) to 12 FDR "
            "antennas (max_fdr_antennas: lambda/2 spacing along the diagonal of uav.frame_area_m2 "
            "= 0.25 at radio.wavelength_m = 0.125), got payload.antennas = 13");
  EXPECT_NE(error_of("", {"payload.antennas=1"}).find("got payload.antennas = 1"),
            std::string::npos);
  EXPECT_TRUE(loads("payload: {type: ris, antennas: 40}\n"));
}

TEST(ScenarioValidation, RejectsPayloadHeavierThanThrust) {
  // 12 x 1.125 kg + 3.25 kg = 16.75 kg < 17 kg lifts; 12 x 1.25 kg + 3.25 kg = 18.25 kg does not.
  // (At 3 kW of hover the 45 Wh pack would sag through its cut-off: 100 Wh holds it.)
  EXPECT_TRUE(loads("payload: {antenna_weight_kg: 1.125}\nuav: {battery_wh: 100}\n"));
  EXPECT_EQ(error_of("payload:\n  antenna_weight_kg: 1.25\n"),
            "test.yaml:2: payload.antenna_weight_kg: expected frame + payload below "
            "uav.max_thrust_kg = 17 kg, got uav.mass_kg 3.25 kg + payload 15 kg "
            "(payload.antennas x payload.antenna_weight_kg) = 18.25 kg: the UAV cannot lift off");
  // Exactly at the limit (11 kg + 12 x 0.5 kg = 17 kg) is still too heavy: no thrust is
  // left to climb or fly.
  EXPECT_NE(error_of("uav: {mass_kg: 11}\npayload: {antenna_weight_kg: 0.5}\n")
                .find("the UAV cannot lift off"),
            std::string::npos);
  EXPECT_NE(error_of("", {"uav.max_thrust_kg=3"}).find("--set: uav.max_thrust_kg: expected frame "),
            std::string::npos);
}

TEST(ScenarioValidation, RejectsGnOutsideArea) {
  EXPECT_EQ(error_of("ground_nodes:\n  positions_m:\n    - [0, 0]\n    - [376, 0]\n"),
            "test.yaml:4: ground_nodes.positions_m[1]: expected a GN inside the area [-375, "
            "375]^2 m (area.side_m = 750), got [376, 0]");
  // Shrinking the area after listing positions is caught too, at the area's line.
  EXPECT_NE(error_of("ground_nodes:\n  positions_m: [[300, 0]]\narea:\n  side_m: 500\n")
                .find("test.yaml:2: ground_nodes.positions_m[0]: expected a GN inside the area "
                      "[-250, 250]^2"),
            std::string::npos);
}

TEST(ScenarioValidation, RejectsAltitudeBelowBs) {
  EXPECT_EQ(error_of("uav:\n  altitude_m: 15\n"),
            "test.yaml:2: uav.altitude_m: expected an altitude above the BS height 15 m "
            "(base_station.position_m z), got 15");
  EXPECT_NE(
      error_of("", {"base_station.position_m=[0, 0, 150]"})
          .find("--set: base_station.position_m: expected an altitude above the BS height 150"),
      std::string::npos);
  EXPECT_NE(error_of("ground_nodes: {height_m: 120}\n").find("above the GN height"),
            std::string::npos);
}

TEST(ScenarioValidation, RejectsBsOutsideAreaOrUnderground) {
  EXPECT_EQ(error_of("base_station:\n  position_m: [400, 0, 15]\n"),
            "test.yaml:2: base_station.position_m: expected the BS inside the area [-375, 375]^2 m "
            "(area.side_m = 750), got [400, 0, 15]");
  EXPECT_NE(
      error_of("", {"base_station.position_m=[0, 0, -1]"}).find("expected a BS height z >= 0"),
      std::string::npos);
}

TEST(ScenarioValidation, RejectsBatteryHeavierThanUav) {
  EXPECT_NE(error_of("uav: {battery_weight_kg: 3.25}\n")
                .find("uav.battery_weight_kg: expected the battery to be part of uav.mass_kg"),
            std::string::npos);
}

TEST(ScenarioValidation, RejectsMotorWithoutPositivePower) {
  EXPECT_NE(error_of("uav:\n  motor: {c1_w_per_kg2: 0, c2_w_per_kg: -10, c3_w: 1}\n")
                .find("test.yaml:2: uav.motor: expected a motor fit with positive thrust power"),
            std::string::npos);
}

TEST(ScenarioValidation, RejectsStepLongerThanSlotOrLoggingFasterThanSteps) {
  EXPECT_NE(
      error_of("", {"physics.step_s=2"}).find("expected a step no longer than planner.slot_s"),
      std::string::npos);
  EXPECT_NE(error_of("", {"physics.log_rate_hz=2000"}).find("at most one log sample per step"),
            std::string::npos);
  EXPECT_TRUE(loads("physics: {log_rate_hz: 1000, step_s: 0.001}\n"));
}

TEST(ScenarioValidation, RandomPlacementIsDeterministicAndInsideArea) {
  const Scenario a =
      load_scenario("seed: 7\nground_nodes: {count: 200}\narea: {side_m: 500}\n", "a");
  const Scenario b =
      load_scenario("seed: 7\nground_nodes: {count: 200}\narea: {side_m: 500}\n", "b");
  ASSERT_EQ(a.ground_nodes.positions_m.size(), 200u);
  EXPECT_EQ(a.ground_nodes.positions_m, b.ground_nodes.positions_m);
  EXPECT_FALSE(a.ground_nodes.positions_explicit);
  double max_abs = 0.0;
  for (const auto& p : a.ground_nodes.positions_m) {
    EXPECT_LE(std::abs(p.x()), 250.0);
    EXPECT_LE(std::abs(p.y()), 250.0);
    max_abs = std::max({max_abs, std::abs(p.x()), std::abs(p.y())});
  }
  EXPECT_GT(max_abs, 200.0);  // spread over the area, not squeezed near the centre

  // The documented stream: Rng(derive_seed(seed, 0)), x then y per GN, in [-L/2, L/2).
  Rng rng(derive_seed(7, 0));
  for (const auto& p : a.ground_nodes.positions_m) {
    const double x = rng.uniform(-250.0, 250.0);
    const double y = rng.uniform(-250.0, 250.0);
    EXPECT_EQ(p, Eigen::Vector2d(x, y));
  }

  const Scenario c =
      load_scenario("seed: 8\nground_nodes: {count: 200}\narea: {side_m: 500}\n", "c");
  EXPECT_NE(a.ground_nodes.positions_m, c.ground_nodes.positions_m);
  // Fewer GNs from the same seed are a prefix: placement does not depend on count.
  const Scenario d = load_scenario("seed: 7\nground_nodes: {count: 3}\narea: {side_m: 500}\n", "d");
  ASSERT_EQ(d.ground_nodes.positions_m.size(), 3u);
  EXPECT_EQ(d.ground_nodes.positions_m[2], a.ground_nodes.positions_m[2]);
}

}  // namespace
}  // namespace skyrelay::scenarios

namespace skyrelay::scenarios {
namespace {

TEST(ScenarioValidation, RefusesAVehicleThatCannotHoverWithMarginAndSaysByHowMuch) {
  // zeng2019's rotors lift about 2x its own 2 kg: they cannot carry the paper's 3.35 kg FDR
  // frame with the 1.3 thrust-to-weight margin, while the AT4130 vehicle can.
  EXPECT_TRUE(loads("", {"uav.vehicle=at4130"}));
  const std::string e = error_of("", {"uav.vehicle=zeng2019", "uav.mass_kg=6"});
  EXPECT_NE(e.find("expected a vehicle that can hover with margin"), std::string::npos) << e;
  EXPECT_NE(e.find("zeng2019"), std::string::npos) << e;
  EXPECT_NE(e.find("lighten it by"), std::string::npos) << e;
  // table_fit checks T_max instead: the same mass passes there.
  EXPECT_TRUE(loads("", {"uav.vehicle=zeng2019", "uav.mass_kg=6", "physics.power=table_fit"}));
}

TEST(ScenarioValidation, RefusesManualGainsThatDestabiliseTheAttitudeLoop) {
  // The old fixed gains (k_R 144, k_omega 16.8) are unstable for a rotor lag above 0.117 s.
  EXPECT_TRUE(loads("", {"physics.gains=manual", "physics.power=table_fit"}));
  const std::string e = error_of("", {"physics.gains=manual", "physics.power=table_fit",
                                      "physics.motor_time_constant_s=0.12"});
  EXPECT_NE(e.find("for a stable attitude loop"), std::string::npos) << e;
  // Derived gains fly the same rotor.
  EXPECT_TRUE(loads("", {"physics.power=table_fit", "physics.motor_time_constant_s=0.12"}));
}

}  // namespace
}  // namespace skyrelay::scenarios
