#include "skyrelay/planner/plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "planner_fixture.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/planner/sca.hpp"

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

// Energy of a plan recomputed from Zeng's P(V) at each slot's average speed, eq. (14).
double zeng_energy_j(const Problem& pr, const Plan& plan) {
  const std::vector<double> v = slot_speeds_mps(plan.position_m, plan.slot_s);
  double e_j = 0.0;
  for (std::size_t n = 0; n < v.size(); ++n) {
    e_j += (zeng_power_w(pr.power.zeng, v[n]) + pr.power.payload_fixed_power_w +
            pr.power.relay_power_factor * plan.slot_relay_power_w[n]) *
           plan.slot_s;
  }
  return e_j;
}

TEST(Plan, ZengHoverFillsTheBatteryAtZengsHoverPower) {
  const Problem pr = testing::small_zeng_problem();
  const Plan plan = make_plan(pr, {});
  EXPECT_EQ(plan.summary.slots, max_slots(pr.power, 0.0));
  EXPECT_LE(plan.summary.energy_j, pr.power.battery_j);
  EXPECT_GT(plan.summary.energy_j + slot_power_w(pr.power, 0.0, 0.0) * pr.power.slot_s,
            pr.power.battery_j);
  EXPECT_NEAR(plan.summary.energy_j, zeng_energy_j(pr, plan), 1e-9 * plan.summary.energy_j);
  // Zeng's hover power, not the paper's AT4130 fit (about 726 W).
  EXPECT_NEAR(plan.slot_power_w.front(), 168.48 + 18.0, 0.01);
}

TEST(Plan, ZengCircleStaysWithinTheBatteryUnderItsOwnModel) {
  const Problem pr = testing::small_zeng_problem();
  PlannerOptions o;
  o.algorithm = Algorithm::circle;
  const Plan plan = make_plan(pr, o);
  EXPECT_GE(plan.summary.slots, plan.summary.min_slots);
  EXPECT_LE(plan.summary.slots, plan.summary.max_slots);
  EXPECT_GT(plan.summary.size_m, 0.0);
  EXPECT_LE(plan.summary.energy_j, pr.power.battery_j);
  EXPECT_NEAR(plan.summary.energy_j, zeng_energy_j(pr, plan), 1e-9 * plan.summary.energy_j);
  EXPECT_EQ(trajectory_violation(pr, plan.position_m, plan.served_gn), "");
  // Battery-exact: the circle flies faster than P(V) = P(0), where flight costs more than
  // hovering, so the paper-model energy of the same path would be far above the battery.
  double fastest = 0.0;
  for (double v : plan.slot_speed_mps) fastest = std::max(fastest, v);
  EXPECT_GT(zeng_power_w(pr.power.zeng, fastest), zeng_power_w(pr.power.zeng, 0.0));
  EXPECT_GT(plan.summary.energy_j, 0.99 * pr.power.battery_j);
}

// check_plan: every limit the vehicle keeps, named by slot and margin; a plan the planner made
// passes, each broken limit is found where it is broken.
TEST(Plan, CheckFindsEveryBrokenLimitAtItsSlotAndPassesThePlannersOwnPlans) {
  Problem pr = fdr_problem();
  pr.power.max_accel_mps2 = 2.0;
  PlannerOptions circle;
  circle.algorithm = Algorithm::circle;
  for (const PlannerOptions& o : {PlannerOptions{}, circle}) {
    EXPECT_TRUE(check_plan(pr, make_plan(pr, o)).empty()) << to_string(o.algorithm);
  }
  const Plan good = make_plan(pr, circle);
  auto first = [&](const Plan& p) {
    const std::vector<PlanViolation> v = check_plan(pr, p);
    return v.empty() ? PlanViolation{PlanLimit::finite, -2, 0, 0, "none"} : v.front();
  };
  {  // A jump of 90 m in slot 20: too fast there, and accelerating at slots 19 and 20.
    Plan p = good;
    p.position_m[20].x() += 90.0;
    const std::vector<PlanViolation> v = check_plan(pr, p);
    ASSERT_FALSE(v.empty());
    EXPECT_EQ(v.front().limit, PlanLimit::speed);
    EXPECT_TRUE(v.front().slot == 20 || v.front().slot == 21) << v.front().message;
    EXPECT_GT(v.front().value, pr.power.max_speed_mps);
    EXPECT_NE(v.front().message.find("above 17.22 m/s by"), std::string::npos) << v.front().message;
    EXPECT_TRUE(std::any_of(v.begin(), v.end(),
                            [](const PlanViolation& x) { return x.limit == PlanLimit::acceleration; }));
  }
  {  // A waypoint that is not a number: nothing else is judged.
    Plan p = good;
    p.position_m[7].y() = std::nan("");
    const PlanViolation v = first(p);
    EXPECT_EQ(v.limit, PlanLimit::finite);
    EXPECT_EQ(v.slot, 7);
  }
  {  // An open path: the flight would not end where it starts.
    Plan p = good;
    p.position_m.back().x() += 5.0;
    EXPECT_EQ(first(p).limit, PlanLimit::closure);
  }
  {  // Outside the area, and off the flight altitude.
    Plan p = good;
    for (auto& q : p.position_m) q.z() += 3.0;
    EXPECT_EQ(first(p).limit, PlanLimit::altitude);
  }
  {  // More slots than the budget holds: the energy runs past it from some slot on.
    Plan p = good;
    p.position_m.insert(p.position_m.end() - 1, 200, p.position_m.front());
    p.served_gn.insert(p.served_gn.end() - 1, 200, -1);
    const PlanViolation v = first(p);
    EXPECT_EQ(v.limit, PlanLimit::energy);
    EXPECT_GT(v.slot, 0);
    EXPECT_LT(v.slot, static_cast<int>(p.position_m.size()));
    EXPECT_GT(v.value, pr.power.battery_j);
  }
  {  // A schedule naming a GN that does not exist.
    Plan p = good;
    p.served_gn[3] = 3;
    EXPECT_EQ(first(p).limit, PlanLimit::finite);
  }
}

}  // namespace
}  // namespace skyrelay::planner
