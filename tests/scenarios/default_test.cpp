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

TEST(EmbeddedDefault, AScenarioFileInheritsExactlyTheEmbeddedDefault) {
  // One set of defaults: an empty file, a file that sets nothing but comments, and the
  // embedded default resolve to the same scenario, key for key.
  const Scenario fig5 = load_default_scenario();
  EXPECT_EQ(to_yaml(load_scenario("", "empty.yaml")), to_yaml(fig5));
  EXPECT_EQ(to_yaml(load_scenario("# nothing\n", "comments.yaml")), to_yaml(fig5));
  // Copying the default's GN layout into a file changes nothing else (it once moved the
  // noise by 30 dB).
  std::string pinned = "ground_nodes:\n  positions_m:\n";
  for (const auto& p : fig5.ground_nodes.positions_m) {
    pinned += "    - [" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + "]\n";
  }
  const Scenario copied = load_scenario(pinned, "pinned.yaml");
  EXPECT_EQ(copied.radio.noise_power_dbm, fig5.radio.noise_power_dbm);
  EXPECT_EQ(copied.render.enabled, fig5.render.enabled);
  EXPECT_EQ(copied.render.width_px, fig5.render.width_px);
}

TEST(EmbeddedDefault, ShowMarksWhereGivenKeysCameFromAndDiffPrintsOnlyThem) {
  KeyOrigins origins;
  const Scenario s = load_scenario("seed: 4\nradio:\n  noise_power_dbm: -100\n", "mine.yaml",
                                   {"uav.mass_kg=3"}, &origins);
  EXPECT_EQ(origins, (KeyOrigins{{"seed", "mine.yaml:1"},
                                 {"radio.noise_power_dbm", "mine.yaml:3"},
                                 {"uav.mass_kg", "--set"}}));
  const std::string diff = to_yaml(s, origins, true);
  EXPECT_NE(diff.find("seed: 4  # <- mine.yaml:1"), std::string::npos) << diff;
  EXPECT_NE(diff.find("<- mine.yaml:3"), std::string::npos) << diff;
  EXPECT_NE(diff.find("mass_kg: 3  # <- --set"), std::string::npos) << diff;
  EXPECT_EQ(diff.find("battery_wh"), std::string::npos) << "a default printed: " << diff;
  EXPECT_EQ(diff.find("physics:"), std::string::npos) << "an untouched section: " << diff;
  // The diff is a scenario file: loaded, it gives the same scenario.
  EXPECT_EQ(to_yaml(load_scenario(diff, "diff.yaml")), to_yaml(s));
  // The full listing marks the same keys and still round-trips.
  const std::string full = to_yaml(s, origins, false);
  EXPECT_NE(full.find("battery_wh"), std::string::npos);
  EXPECT_EQ(to_yaml(load_scenario(full, "full.yaml")), to_yaml(s));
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
