// Radio v2 keys: radio.attitude_aware, radio.channel, radio.ris.*, radio.fdr.*, radio.a2g.*,
// planner.attitude_aware; their defaults, their errors, and their SI model.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "skyrelay/common/units.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    load_scenario(yaml, "test.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ScenarioError for:\n" << yaml;
  return {};
}

TEST(RadioKeys, DefaultsAreTheIdealLinkOfThePaper) {
  const Scenario s = load_scenario("", "empty.yaml");
  EXPECT_FALSE(s.radio.attitude_aware);
  EXPECT_EQ(s.radio.channel, radio::Channel::free_space);
  EXPECT_FALSE(s.planner.attitude_aware);
  const radio::OrientedModel m = oriented_model(s);
  EXPECT_FALSE(m.attitude_aware);
  EXPECT_EQ(m.ris.phase_tracking, radio::PhaseTracking::slot);
  EXPECT_NEAR(m.ris.element_gain, radio::element_pattern_gain(3.0), 1e-12);  // lossless cos^3
  // The panel faces down: its normal (panel z) is body -z.
  EXPECT_NEAR((m.ris.R_body_panel * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 0, -1)).norm(),
              0.0, 1e-12);
  EXPECT_EQ(m.fdr.pattern, radio::AntennaPattern::isotropic);
}

TEST(RadioKeys, RisGridIsRowsTimesColumnsOfTheElements) {
  for (const auto& [m, rows, cols] : std::vector<std::tuple<int, int, int>>{
           {1400, 35, 40}, {1600, 40, 40}, {1000, 25, 40}, {1300, 26, 50}}) {
    const Scenario s =
        load_scenario("payload: {type: ris, elements: " + std::to_string(m) + "}\n", "t.yaml");
    const radio::OrientedModel om = oriented_model(s);
    EXPECT_EQ(om.ris.rows, rows) << m;
    EXPECT_EQ(om.ris.columns, cols) << m;
  }
  const Scenario s =
      load_scenario("payload: {type: ris, elements: 1400}\nradio: {ris: {rows: 28}}\n", "t.yaml");
  EXPECT_EQ(oriented_model(s).ris.columns, 50);
}

TEST(RadioKeys, BadValuesNameFileLineKeyExpectedAndFound) {
  const std::string tracking = error_of("radio:\n  ris:\n    phase_tracking: sometimes\n");
  EXPECT_NE(tracking.find("test.yaml:3"), std::string::npos) << tracking;
  EXPECT_NE(tracking.find("radio.ris.phase_tracking"), std::string::npos) << tracking;
  EXPECT_NE(tracking.find("expected one of slot|step, got sometimes"), std::string::npos)
      << tracking;
  const std::string channel = error_of("radio: {channel: free-space}\n");
  EXPECT_NE(channel.find("expected one of free_space|air_to_ground"), std::string::npos);
  EXPECT_NE(channel.find("did you mean `free_space`"), std::string::npos) << channel;
  const std::string pattern = error_of("radio: {fdr: {pattern: patch}}\n");
  EXPECT_NE(pattern.find("expected one of isotropic|cos_q, got patch"), std::string::npos)
      << pattern;
  const std::string rows =
      error_of("payload: {type: ris, elements: 1400}\nradio: {ris: {rows: 33}}\n");
  EXPECT_NE(rows.find("radio.ris.rows"), std::string::npos) << rows;
  EXPECT_NE(rows.find("expected a divisor of payload.elements = 1400"), std::string::npos) << rows;
  const std::string boresight = error_of("radio: {fdr: {boresight_body: [0, 0, 0]}}\n");
  EXPECT_NE(boresight.find("expected a non-zero direction"), std::string::npos) << boresight;
  const std::string q = error_of("radio: {ris: {pattern_q: -1}}\n");
  EXPECT_NE(q.find("expected a number in [0, 100], got -1"), std::string::npos) << q;
}

TEST(RadioKeys, PlannerAttitudeAwareNeedsTheAttitudeAwareRadio) {
  const std::string e = error_of("planner: {attitude_aware: true}\n");
  EXPECT_NE(e.find("planner.attitude_aware"), std::string::npos) << e;
  EXPECT_NE(e.find("expected radio.attitude_aware = true"), std::string::npos) << e;
  EXPECT_NO_THROW(
      load_scenario("planner: {attitude_aware: true}\nradio: {attitude_aware: true}\n", "t.yaml"));
}

TEST(RadioKeys, ModelConvertsToSi) {
  const Scenario s = load_scenario(
      "radio:\n  channel: air_to_ground\n  a2g: {environment: suburban, rician_k_db: 3}\n"
      "  ris: {element_gain_db: 3, mount_rpy_deg: [0, 90, 0]}\n"
      "  fdr: {pattern: cos_q, pattern_q: 2, boresight_body: [0, 0, -2]}\n",
      "t.yaml");
  const radio::OrientedModel m = oriented_model(s);
  EXPECT_EQ(m.channel, radio::Channel::air_to_ground);
  EXPECT_EQ(m.a2g.environment, radio::A2gEnvironment::suburban);
  EXPECT_NEAR(m.a2g.rician_k, db_to_linear(3.0), 1e-12);
  EXPECT_NEAR(m.ris.element_gain, db_to_linear(3.0), 1e-12);
  // Pitched by 90 degrees: the panel normal is body -x... +x? R_y(90) z = +x.
  EXPECT_NEAR((m.ris.R_body_panel * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(),
              0.0, 1e-12);
  EXPECT_NEAR((m.fdr.boresight_body - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace skyrelay::scenarios
