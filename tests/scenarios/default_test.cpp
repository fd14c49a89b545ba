// The scenario compiled into the binary is the paper's Fig. 5 setting.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios {
namespace {

TEST(EmbeddedDefault, EmbeddedDefaultIsFig5) {
  const Scenario s = load_default_scenario();
  EXPECT_EQ(s.payload.type, PayloadType::fdr);
  EXPECT_EQ(s.payload.antennas, 12);
  EXPECT_EQ(s.ground_nodes.count, 10);
  EXPECT_EQ(s.ground_nodes.positions_m.size(), 10u);
  EXPECT_FALSE(s.ground_nodes.positions_explicit);
  EXPECT_EQ(s.area.side_m, 750.0);
  EXPECT_EQ(s.radio.noise_power_dbm, -84.0);  // caption "-114 dB" read as dBW
  EXPECT_EQ(s.uav.battery_wh, 45.0);
  EXPECT_EQ(s.uav.motor.name, "AT4130_KV230");
  EXPECT_EQ(s.seed, 1u);
  EXPECT_NE(default_scenario_yaml().find("Fig. 5"), std::string::npos);
}

TEST(EmbeddedDefault, DiffersFromBuiltInsOnlyInNoiseAndVideo) {
  Scenario fig5 = load_default_scenario();
  const Scenario builtin = load_scenario("", "empty.yaml");
  EXPECT_NE(fig5.radio.noise_power_dbm, builtin.radio.noise_power_dbm);
  fig5.radio.noise_power_dbm = builtin.radio.noise_power_dbm;
  EXPECT_TRUE(fig5.render.enabled);
  fig5.render = builtin.render;
  EXPECT_EQ(to_yaml(fig5), to_yaml(builtin));
}

TEST(EmbeddedDefault, TakesOverrides) {
  const Scenario s = load_default_scenario({"payload.antennas=6", "seed=2"});
  EXPECT_EQ(s.payload.antennas, 6);
  EXPECT_NE(s.ground_nodes.positions_m, load_default_scenario().ground_nodes.positions_m);
  try {
    load_default_scenario({"payload.antenas=6"});
    FAIL() << "no ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--set: payload.antenas: unknown key; did you mean `payload.antennas`?");
  }
}

TEST(EmbeddedDefault, EmbeddedTextIsTheSourceFile) {
  // Guards the build's embedding: a stale copy would run a different scenario.
  const char* root = std::getenv("SKYRELAY_SOURCE_DIR");
  if (root == nullptr) GTEST_SKIP() << "SKYRELAY_SOURCE_DIR not set (set by ctest)";
  std::ifstream in(std::string(root) + "/scenarios/default.yaml", std::ios::binary);
  ASSERT_TRUE(in) << root;
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_EQ(default_scenario_yaml(), text.str());
}

}  // namespace
}  // namespace skyrelay::scenarios
