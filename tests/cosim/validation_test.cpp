// Physics vs the analytic power models: the claims docs/VALIDATION.md makes.

#include "skyrelay/cosim/validation.hpp"

#include <gtest/gtest.h>

#include <iostream>

#include "skyrelay/cosim/run.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

class Validation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    results_ = new std::vector<ManoeuvreResult>(
        validate(canonical_manoeuvres(scenarios::load_default_scenario())));
    std::cout << validation_table(*results_);
  }
  static void TearDownTestSuite() {
    delete results_;
    results_ = nullptr;
  }
  static const std::vector<ManoeuvreResult>& results() { return *results_; }

 private:
  static std::vector<ManoeuvreResult>* results_;
};
std::vector<ManoeuvreResult>* Validation::results_ = nullptr;

TEST_F(Validation, HoverPhysicsEnergyWithinOnePercentOfPaperModel) {
  int hovers = 0;
  for (const auto& r : results()) {
    if (r.name.rfind("hover", 0) != 0) continue;
    ++hovers;
    EXPECT_LT(std::abs(r.rel_error_paper), 0.01) << r.name;
  }
  EXPECT_EQ(hovers, 2);
}

TEST_F(Validation, KinematicModelWithinThreePercentOfPhysicsForEveryManoeuvre) {
  ASSERT_EQ(results().size(), 7u);
  for (const auto& r : results()) EXPECT_LT(std::abs(r.rel_error_kinematic), 0.03) << r.name;
}

TEST_F(Validation, PaperModelNeverBelowPhysicsInConstantSpeedCruise) {
  int cruises = 0;
  for (const auto& r : results()) {
    if (r.cruise_slots == 0) continue;
    ++cruises;
    EXPECT_GE(r.cruise_energy_paper_j, r.cruise_energy_physics_j) << r.name;
    std::cout << r.name << ": the paper model over-estimates steady cruise energy by "
              << 100.0 * (r.cruise_energy_paper_j / r.cruise_energy_physics_j - 1.0) << " %\n";
  }
  EXPECT_EQ(cruises, 3);
}

TEST_F(Validation, TrackingRmsBelowHalfMetreInCalmAir) {
  for (const auto& r : results()) EXPECT_LT(r.tracking_rms_m, 0.5) << r.name;
}

TEST_F(Validation, NoManoeuvreEmptiesTheBattery) {
  for (const auto& r : results()) EXPECT_FALSE(r.battery_depleted) << r.name;
}

TEST(ValidationPaths, WaypointsStopAtVerticesAndCloseTheLoop) {
  const auto q = waypoints_along({{0, 0}, {100, 0}, {0, 0}}, {1}, 10.0, 2.0, 100.0, 1.0);
  ASSERT_GE(q.size(), 20u);
  EXPECT_EQ(q.front(), q.back());
  double max_x = 0.0, max_step = 0.0;
  for (std::size_t i = 1; i < q.size(); ++i) {
    max_x = std::max(max_x, q[i].x());
    max_step = std::max(max_step, (q[i] - q[i - 1]).norm());
  }
  EXPECT_NEAR(max_x, 100.0, 1e-3);   // reaches the far vertex (to the 1 ms march)
  EXPECT_LE(max_step, 10.0 + 1e-9);  // never faster than the cruise speed
  // Accelerating at 2 m/s^2 from rest: 1 m after the first second, 4 m after two.
  EXPECT_NEAR(q[1].x(), 1.0, 0.01);
  EXPECT_NEAR(q[2].x(), 4.0, 0.01);
}

TEST(BulletRun, PlannedFlightNeverEmptiesTheBatteryAndLogsTheRigidBody) {
  for (const char* payload : {"payload.type=fdr", "payload.type=ris"}) {
    const RunRecord r = run(scenarios::load_default_scenario({payload, "physics.log_rate_hz=10"}));
    EXPECT_EQ(r.engine, "bullet");
    EXPECT_TRUE(r.rigid_body);
    EXPECT_LT(r.battery_depleted_at_s, 0.0) << payload;
    EXPECT_LE(r.flown_energy_j, r.battery_j) << payload;
    // Hover: physics draws what the model planned, within 1 %.
    EXPECT_NEAR(r.flown_energy_j / r.plan.summary.energy_j, 1.0, 0.01) << payload;
    EXPECT_EQ(r.trace.attitude_wxyz.size(), r.trace.time_s.size());
    double sum_thrust = 0.0;
    for (double t : r.trace.motor_thrust_n[r.trace.time_s.size() / 2]) sum_thrust += t;
    EXPECT_GT(sum_thrust, 30.0);  // ~ m g at hover
  }
}

TEST(BulletRun, SameScenarioSameBits) {
  const auto s = scenarios::load_default_scenario(
      {"environment.turbulence=true", "physics.log_rate_hz=10", "uav.battery_wh=5"});
  const RunRecord a = run(s), b = run(s);
  EXPECT_EQ(a.trace.position_m, b.trace.position_m);
  EXPECT_EQ(a.trace.motor_power_w, b.trace.motor_power_w);
  EXPECT_EQ(a.flown_energy_j, b.flown_energy_j);
}

}  // namespace
}  // namespace skyrelay::cosim
