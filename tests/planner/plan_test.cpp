#include "skyrelay/planner/plan.hpp"

#include <gtest/gtest.h>

#include "skyrelay/common/units.hpp"

namespace skyrelay::planner {
namespace {

Problem fdr_problem() {
  Problem pr;
  pr.gn_world_m = {{200, 100, 0}, {-200, 150, 0}, {50, -300, 0}};
  pr.link.payload = radio::Payload::fdr;
  pr.link.params.noise_power_w = dbm_to_w(-84.0);
  pr.power.motor = motor_at4130_kv230();
  pr.power.payload_weight_kg = 12 * 8e-3;
  pr.power.payload_fixed_power_w = 12 * 1.5;
  pr.power.relay_power_factor = 2.875;
  return pr;
}

TEST(Plan, HoverUsesTheWholeBatteryAndNoMore) {
  const Problem pr = fdr_problem();
  const Plan plan = make_plan(pr, {});
  EXPECT_EQ(plan.summary.slots, 223);
  EXPECT_LE(plan.summary.energy_j, pr.power.battery_j);
  // One more slot at hover power would not fit.
  EXPECT_GT(plan.summary.energy_j + slot_power_w(pr.power, 0.0, 0.0) * pr.power.slot_s,
            pr.power.battery_j);
  for (const auto& q : plan.position_m) EXPECT_EQ(q, Eigen::Vector3d(0, 0, 100));
}

TEST(Plan, HoverOptimalScheduleEqualisesBitsWithinOneSlot) {
  const Plan plan = make_plan(fdr_problem(), {});
  ASSERT_TRUE(plan.summary.outage_gns.empty());
  const double spread = plan.gn_bits.maxCoeff() - plan.gn_bits.minCoeff();
  double max_rate = 0.0;
  for (double r : plan.slot_rate_bps) max_rate = std::max(max_rate, r);
  EXPECT_LE(spread, max_rate * plan.slot_s + 1e-6);
  EXPECT_NEAR(plan.summary.r_min_bits, plan.gn_bits.minCoeff(), 1e-9);
  EXPECT_LE(plan.summary.r_min_bits, plan.summary.schedule_bound_bits * (1 + 1e-12));
}

TEST(Plan, OptimalScheduleBeatsBenchmarkAtHover) {
  PlannerOptions bench;
  bench.schedule = ScheduleKind::benchmark;
  const Problem pr = fdr_problem();
  EXPECT_GE(make_plan(pr, {}).summary.r_min_bits, make_plan(pr, bench).summary.r_min_bits);
}

TEST(Plan, TooSmallBatteryIsAClearError) {
  Problem pr = fdr_problem();
  pr.power.battery_j = 100.0;  // less than one second at ~726 W
  try {
    (void)make_plan(pr, {});
    FAIL() << "expected PlanError";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot power one slot"), std::string::npos) << e.what();
  }
}

TEST(Plan, UnreachableGnIsReportedAsOutage) {
  Problem pr = fdr_problem();
  pr.link.params.snr_threshold = db_to_linear(200.0);
  const Plan plan = make_plan(pr, {});
  EXPECT_EQ(plan.summary.r_min_bits, 0.0);
  EXPECT_EQ(plan.summary.outage_gns.size(), 3u);
}

}  // namespace
}  // namespace skyrelay::planner
