// The planner's guarantee, checked by the first-principles flight: for every algorithm and power
// model on three layouts, the Bullet flight (BEMT rotors, motors, battery circuit) in calm air
// never empties the battery and delivers at least 98 % of the planned r_min, or the combination
// is refused before anything runs, with a message naming the key.

#include <gtest/gtest.h>

#include <iostream>
#include <string>
#include <tuple>
#include <vector>

#include "skyrelay/cosim/run.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

using Case = std::tuple<std::string, std::string, int>;  // algorithm, power model, seed

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return std::get<0>(info.param) + "_" + std::get<1>(info.param) + "_seed" +
         std::to_string(std::get<2>(info.param));
}

class Guarantee : public ::testing::TestWithParam<Case> {};

TEST_P(Guarantee, CalmAirFlightNeverEmptiesTheBatteryAndDeliversThePlan) {
  const auto& [algorithm, model, seed] = GetParam();
#if defined(__SANITIZE_ADDRESS__)
  // The sanitizer build checks memory on one layout; the release build runs the whole matrix.
  if (seed != 1) GTEST_SKIP() << "the full matrix runs in the release build";
#endif
  // 20 Wh keeps flights short; -100 dBm puts every GN within reach of some position, so every
  // flying algorithm has an r_min > 0 to keep. The plan's budget ends at its reserve, below the
  // battery failsafe's critical level, and holds no landing from altitude: the failsafe is off
  // here, the guarantee is the plan's (docs/PHYSICS.md, "Battery failsafe").
  const scenarios::Scenario s = scenarios::load_default_scenario(
      {"planner.algorithm=" + algorithm, "planner.power_model=" + model,
       "seed=" + std::to_string(seed), "uav.battery_wh=20", "radio.noise_power_dbm=-100",
       "physics.battery_failsafe=none", "environment.wind_speed_mps=0", "physics.log_rate_hz=5",
       "render.enabled=false"});
  RunRecord r;
  try {
    r = run(s);
  } catch (const scenarios::ScenarioError& e) {
    // Refused before planning: only an analytic model that underprices this vehicle.
    EXPECT_EQ(model, "zeng") << e.what();
    EXPECT_NE(std::string(e.what()).find("planner.power_model"), std::string::npos) << e.what();
    return;
  }
  EXPECT_EQ(r.outcome, physics::FlightOutcome::completed)
      << "planned " << r.plan.summary.energy_j << " J, flown " << r.flown_energy_j << " J";
  EXPECT_GE(r.flown_r_min_bits, 0.98 * r.plan.summary.r_min_bits)
      << "planned " << r.plan.summary.r_min_bits << " bit";
  if (algorithm != "hover") {
    EXPECT_GT(r.plan.summary.r_min_bits, 0.0);
  }
  // The flown timeline is the plan's: within 2 % of N delta_t. The benchmark shapes keep it
  // even against the (N - 1) delta_t between their first and last waypoint. Algorithm 1's plans
  // may leave and reach rest within one slot (its acceleration rows bound second differences,
  // which allow that); the reference takes up to a slot more for each, so they are held to the
  // N delta_t of the issue.
  const double moves_s = (r.plan.summary.slots - 1) * r.plan.slot_s;
  const double slots_s = r.plan.summary.slots * r.plan.slot_s;
  std::cout << "timeline " << algorithm << "/" << model << " seed " << seed << ": "
            << r.flight_time_s << " s flown for " << r.plan.summary.slots << " slots\n";
  EXPECT_LE(r.flight_time_s, 1.02 * (algorithm == "alg1" ? slots_s : moves_s))
      << r.flight_time_s << " s for " << r.plan.summary.slots << " slots";
}

INSTANTIATE_TEST_SUITE_P(
    Matrix, Guarantee,
    ::testing::Combine(::testing::Values("hover", "circle", "rhombus", "spiral", "alg1"),
                       ::testing::Values("paper", "zeng", "kinematic", "physics"),
                       ::testing::Values(1, 2, 3)),
    case_name);

}  // namespace
}  // namespace skyrelay::cosim
