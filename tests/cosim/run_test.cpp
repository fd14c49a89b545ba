#include "skyrelay/cosim/run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "skyrelay/cosim/flight.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;

scenarios::Scenario small_scenario() {
  // Coarse steps keep the test fast; they divide the slot as the loop requires.
  return scenarios::load_default_scenario(
      {"physics.engine=kinematic", "physics.step_s=0.01", "physics.log_rate_hz=10"});
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("skyrelay_run_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Run, HoverFlightDeliversExactlyThePlannedBits) {
  const RunRecord r = run(small_scenario());
  ASSERT_EQ(r.flown_gn_bits.size(), r.plan.gn_bits.size());
  for (Eigen::Index k = 0; k < r.plan.gn_bits.size(); ++k) {
    EXPECT_NEAR(r.flown_gn_bits[k], r.plan.gn_bits[k], 1e-9 * (1.0 + r.plan.gn_bits[k])) << k;
  }
  EXPECT_NEAR(r.flown_energy_j, r.plan.summary.energy_j, 1e-6 * r.plan.summary.energy_j);
  EXPECT_NEAR(r.flight_time_s, r.plan.summary.slots * r.plan.slot_s, 1e-9);
  EXPECT_LE(r.flown_energy_j, r.battery_j);
}

TEST(Run, DefaultScenarioIsFig5SettingWith223Slots) {
  const RunRecord r = run(small_scenario());
  EXPECT_EQ(r.payload, "fdr");
  EXPECT_EQ(r.gn_world_m.size(), 10u);
  EXPECT_EQ(r.plan.summary.slots, 223);  // 162 kJ / 725.65 W, Table I
}

TEST(Run, StepThatDoesNotDivideTheSlotIsRejected) {
  EXPECT_THROW(run(scenarios::load_default_scenario({"physics.step_s=0.3"})),
               scenarios::ScenarioError);
  // The controller must update on whole steps too.
  EXPECT_THROW(run(scenarios::load_default_scenario({"physics.step_s=0.01"})),
               scenarios::ScenarioError);
}

TEST(Run, KinematicPlaybackMovesInStraightLinesBetweenWaypoints) {
  planner::Plan plan;
  plan.slot_s = 2.0;
  plan.position_m = {{0, 0, 100}, {10, 0, 100}, {10, 20, 100}, {0, 0, 100}};
  plan.slot_power_w = {100, 200, 300, 400};
  const FlightSample a = KinematicFlight::sample_at(plan, 1.0);  // slot 0: q[3] -> q[0], at rest
  EXPECT_TRUE(a.p_world_m.isApprox(Eigen::Vector3d(0, 0, 100)));
  const FlightSample b = KinematicFlight::sample_at(plan, 3.0);  // slot 1, halfway q[0] -> q[1]
  EXPECT_TRUE(b.p_world_m.isApprox(Eigen::Vector3d(5, 0, 100)));
  EXPECT_TRUE(b.v_world_mps.isApprox(Eigen::Vector3d(5, 0, 0)));
  EXPECT_DOUBLE_EQ(b.power_w, 200.0);
  KinematicFlight f(plan, 0.5);
  for (int i = 0; i < 16; ++i) f.step();
  EXPECT_NEAR(f.state().energy_j, (100 + 200 + 300 + 400) * 2.0, 1e-9);
}

TEST(Run, LogHoldsTheRequiredDatasetsWithUnits) {
  const fs::path dir = temp_dir("log");
  const RunRecord r = run(small_scenario());
  write_run_log(dir / "run.h5", r);
  const H5Reader rd(dir / "run.h5");
  for (const char* path :
       {"/scenario/gn_position_m", "/scenario/bs_position_m", "/plan/position_m", "/plan/served_gn",
        "/plan/slot_power_w", "/plan/slot_rate_bps", "/plan/gn_bits", "/sim/time_s",
        "/sim/position_m", "/sim/velocity_mps", "/sim/power_w", "/sim/energy_j", "/radio/served_gn",
        "/radio/snr_db", "/radio/rate_bps", "/radio/gn_bits"}) {
    ASSERT_TRUE(rd.exists(path)) << path;
    EXPECT_TRUE(rd.has_attr(path, "units")) << path;
  }
  EXPECT_EQ(rd.dims("/scenario/gn_position_m"), (std::vector<std::uint64_t>{10, 3}));
  EXPECT_EQ(rd.dims("/plan/position_m"), (std::vector<std::uint64_t>{223, 3}));
  EXPECT_EQ(rd.attr_int("/plan", "slots"), 223);
  EXPECT_EQ(rd.attr_string("/plan", "algorithm"), "hover");
  EXPECT_DOUBLE_EQ(rd.attr_double("/plan", "r_min_bits"), r.plan.summary.r_min_bits);
  EXPECT_DOUBLE_EQ(rd.attr_double("/radio", "r_min_bits"), r.flown_r_min_bits);
  EXPECT_EQ(rd.attr_int("/", "seed"), 1);
  EXPECT_NE(rd.attr_string("/", "scenario").find("payload:"), std::string::npos);
  // 223 s at 10 Hz plus the touch-down sample.
  EXPECT_EQ(rd.dims("/sim/time_s"), (std::vector<std::uint64_t>{2231}));
  const std::vector<double> bits = rd.read_double("/radio/gn_bits");
  EXPECT_NEAR(*std::min_element(bits.begin(), bits.end()), r.flown_r_min_bits, 1e-6);
  const std::string text = describe_log(dir / "run.h5");
  EXPECT_NE(text.find("/sim/position_m"), std::string::npos) << text;
  EXPECT_NE(text.find("Mbit"), std::string::npos) << text;
  fs::remove_all(dir);
}

TEST(Run, SameScenarioSameBits) {
  const RunRecord a = run(small_scenario());
  const RunRecord b = run(small_scenario());
  EXPECT_EQ(a.trace.position_m, b.trace.position_m);
  EXPECT_EQ(a.trace.rate_bps, b.trace.rate_bps);
  EXPECT_EQ(a.flown_r_min_bits, b.flown_r_min_bits);
}

TEST(Run, RisScenarioOfTheIssueRuns) {
  const RunRecord r = run(scenarios::load_default_scenario(
      {"payload.type=ris", "payload.elements=1400", "radio.noise_power_dbm=-114",
       "physics.engine=kinematic", "physics.step_s=0.01", "physics.log_rate_hz=10"}));
  EXPECT_EQ(r.payload, "ris");
  EXPECT_EQ(r.plan.summary.slots, 174);  // 162 kJ / 930.74 W, Table I
  EXPECT_GT(r.flown_r_min_bits, 0.0);
}

}  // namespace
}  // namespace skyrelay::cosim
