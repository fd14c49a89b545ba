// In-flight re-scheduling (planner/replan.hpp) and the PA.2 terms it uses (ScheduleTerms).

#include "skyrelay/planner/replan.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "planner_fixture.hpp"
#include "skyrelay/planner/schedule.hpp"
#include "skyrelay/planner/trajectory.hpp"

namespace skyrelay::planner {
namespace {

// A circle benchmark of the small FDR instance in 40 of its 60 hover slots (radius about
// 30 m, flying costs half as much again as hovering): rates vary from slot to slot.
Plan circle_plan(const Problem& pr) {
  return benchmark_plan(pr, Shape::circle, 40, ScheduleKind::optimal);
}

// Bits the plan delivers to each GN in slots [0, n0).
Eigen::VectorXd planned_bits_before(const Plan& p, int n0) {
  Eigen::VectorXd b = Eigen::VectorXd::Zero(p.gn_bits.size());
  for (int n = 0; n < n0; ++n) {
    const int k = p.served_gn[static_cast<std::size_t>(n)];
    if (k >= 0) b[k] += p.slot_rate_bps[static_cast<std::size_t>(n)] * p.slot_s;
  }
  return b;
}

double planned_energy_before(const Plan& p, int n0) {
  double e = 0.0;
  for (int n = 0; n < n0; ++n) e += p.slot_power_w[static_cast<std::size_t>(n)] * p.slot_s;
  return e;
}

TEST(ScheduleTerms, BaseBitsAreAddedToEachGnsTotal) {
  // Two GNs, four slots of about 1 Mbit: GN 0 already has 3 Mbit, so GN 1 needs at least
  // three of the slots and r_min is 3 Mbit (without the base: two slots each).
  Eigen::MatrixXd rate = Eigen::MatrixXd::Constant(2, 4, 1e6);
  rate(0, 0) = 1.1e6;  // slot-dependent, so it goes through the MILP pipeline
  ScheduleTerms terms;
  terms.base_bits = Eigen::Vector2d(3e6, 0.0);
  const ScheduleResult r = optimal_schedule_milp(rate, 1.0, {}, terms);
  ASSERT_EQ(r.served_gn.size(), 4u);
  int to_gn1 = 0;
  for (int k : r.served_gn) to_gn1 += k == 1;
  EXPECT_GE(to_gn1, 3);
  EXPECT_GE(r.gn_bits[0], 3e6);  // totals include the base
  EXPECT_DOUBLE_EQ(r.r_min_bits, r.gn_bits.minCoeff());
  EXPECT_DOUBLE_EQ(r.r_min_bits, 3e6);
  // Without the base the same rates are split two and two.
  const ScheduleResult plain = optimal_schedule_milp(rate, 1.0, {});
  int plain_gn1 = 0;
  for (int k : plain.served_gn) plain_gn1 += k == 1;
  EXPECT_EQ(plain_gn1, 2);
}

TEST(ScheduleTerms, EnergyRowCapsTheServedSlots) {
  const Eigen::MatrixXd rate = (Eigen::MatrixXd(2, 4) << 1, 2, 3, 4, 4, 3, 2, 1).finished() * 1e6;
  ScheduleTerms terms;
  terms.energy_j = Eigen::MatrixXd::Constant(2, 4, 1.0);
  terms.energy_budget_j = 2.0;  // two slots at most
  const ScheduleResult r = optimal_schedule_milp(rate, 1.0, {}, terms);
  int served = 0;
  for (int k : r.served_gn) served += k >= 0;
  EXPECT_LE(served, 2);
  EXPECT_DOUBLE_EQ(r.r_min_bits, 4e6);  // slot 3 to GN 0 and slot 0 to GN 1
  EXPECT_THROW(optimal_schedule_milp(rate, 1.0, {}, ScheduleTerms{Eigen::Vector3d::Zero(), {}, 0}),
               std::invalid_argument);
}

TEST(Replan, KeepsFlownSlotsRespectsDeliveredBitsAndNeverLowersTheMaxMin) {
  const Problem pr = testing::small_fdr_problem(60.0);
  const Plan plan = circle_plan(pr);
  const int n_count = static_cast<int>(plan.position_m.size());
  ASSERT_GT(n_count, 20);
  const int n0 = n_count / 3;
  // The flight delivered what was planned, except GN 0, which got half of it.
  FlightProgress progress;
  progress.first_slot = n0;
  progress.delivered_bits = planned_bits_before(plan, n0);
  const int short_gn = plan.served_gn[0] >= 0 ? plan.served_gn[0] : 0;
  progress.delivered_bits[short_gn] *= 0.5;
  progress.energy_left_j = pr.power.battery_j - planned_energy_before(plan, n0);  // on plan

  const ReplanResult r = replan(pr, plan, progress);
  EXPECT_EQ(r.scale, 1.0);  // the battery is on plan: no pull
  ASSERT_EQ(r.plan.position_m.size(), plan.position_m.size());
  for (int n = 0; n < n_count; ++n) {
    const auto i = static_cast<std::size_t>(n);
    EXPECT_EQ(r.plan.position_m[i], plan.position_m[i]) << n;
    if (n < n0) {
      EXPECT_EQ(r.plan.served_gn[i], plan.served_gn[i]) << n;
      EXPECT_EQ(r.plan.slot_power_w[i], plan.slot_power_w[i]) << n;
    }
  }
  // r_min counts the delivered bits and the new plan's remaining ones.
  Eigen::VectorXd total = progress.delivered_bits;
  for (int n = n0; n < n_count; ++n) {
    const int k = r.plan.served_gn[static_cast<std::size_t>(n)];
    if (k >= 0) total[k] += r.plan.slot_rate_bps[static_cast<std::size_t>(n)] * r.plan.slot_s;
  }
  EXPECT_NEAR(r.r_min_bits, total.minCoeff(), 1e-6 * total.minCoeff());
  EXPECT_GE(r.r_min_bits, r.stale_r_min_bits);
  EXPECT_GT(r.r_min_bits, r.stale_r_min_bits);  // GN short_gn was behind: the rest helps it
  // Same waypoints: the energy moves only with the FDR's relay power of the served slots.
  EXPECT_NEAR(r.plan.summary.energy_j, plan.summary.energy_j,
              pr.power.relay_power_factor * pr.link.fdr.relay_max_power_w * n_count);
  EXPECT_LE(r.plan.summary.energy_j, pr.power.battery_j);
  // Deterministic.
  const ReplanResult again = replan(pr, plan, progress);
  EXPECT_EQ(again.plan.served_gn, r.plan.served_gn);
  EXPECT_EQ(again.r_min_bits, r.r_min_bits);
}

TEST(Replan, PullsTheRestTowardTheBsWhenTheBatteryRunsAheadOfPlan) {
  const Problem pr = testing::small_fdr_problem(60.0);
  const Plan plan = circle_plan(pr);
  const int n_count = static_cast<int>(plan.position_m.size());
  const int n0 = n_count / 3;
  FlightProgress progress;
  progress.first_slot = n0;
  progress.delivered_bits = planned_bits_before(plan, n0);
  const double on_plan_j = pr.power.battery_j - planned_energy_before(plan, n0);
  // A headwind took 5 % more than planned.
  progress.energy_left_j = on_plan_j - 0.05 * pr.power.battery_j;
  ReplanOptions options;
  const ReplanResult r = replan(pr, plan, progress, options);
  EXPECT_LT(r.scale, 1.0);
  EXPECT_GE(r.scale, 0.0);
  EXPECT_GE(r.ramp_slots, 1);
  EXPECT_LT(r.remaining_energy_j, r.stale_remaining_energy_j);
  // The deficit given back, and as much again (energy_margin = 1).
  const double deficit_j = r.stale_remaining_energy_j - progress.energy_left_j;
  EXPECT_LE(r.remaining_energy_j, progress.energy_left_j - options.energy_margin * deficit_j);
  EXPECT_GT(r.scale, 0.0);
  const Eigen::Vector3d above_bs(pr.bs_world_m.x(), pr.bs_world_m.y(), pr.altitude_m);
  EXPECT_EQ(r.plan.position_m.back(), plan.position_m.back());
  EXPECT_LT((r.plan.position_m.back() - above_bs).norm(), 1e-9);
  const std::vector<double> v_before = slot_speeds_mps(plan.position_m, pr.power.slot_s);
  for (int n = 0; n < n_count; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (n < n0) {
      EXPECT_EQ(r.plan.position_m[i], plan.position_m[i]) << n;
    }
    EXPECT_LE(r.plan.slot_speed_mps[i],
              std::max(pr.power.max_speed_mps, v_before[i]) * (1.0 + 1e-9))
        << n;
    // Never farther from the BS than before.
    EXPECT_LE((r.plan.position_m[i] - above_bs).norm(),
              (plan.position_m[i] - above_bs).norm() + 1e-9)
        << n;
  }
  // With no energy at all nothing fits: the rest is flown on the cheapest pull of the scan,
  // pulled harder and cheaper than with energy left (not always onto the BS: the ramp onto
  // the point above it costs speed too).
  progress.energy_left_j = 0.0;
  const ReplanResult empty = replan(pr, plan, progress);
  EXPECT_LT(empty.scale, r.scale);
  EXPECT_LT(empty.remaining_energy_j, r.remaining_energy_j);
}

TEST(Replan, RefusesBadProgress) {
  const Problem pr = testing::small_fdr_problem(30.0);
  PlannerOptions o;
  const Plan plan = make_plan(pr, o);  // hover
  FlightProgress p;
  p.delivered_bits = Eigen::VectorXd::Zero(3);
  p.energy_left_j = 1e4;
  p.first_slot = 0;
  EXPECT_THROW(replan(pr, plan, p), std::invalid_argument);
  p.first_slot = static_cast<int>(plan.position_m.size());
  EXPECT_THROW(replan(pr, plan, p), std::invalid_argument);
  p.first_slot = 1;
  p.delivered_bits = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(replan(pr, plan, p), std::invalid_argument);
  p.delivered_bits = Eigen::Vector3d(0.0, -1.0, 0.0);
  EXPECT_THROW(replan(pr, plan, p), std::invalid_argument);
  p.delivered_bits = Eigen::VectorXd::Zero(3);
  p.energy_left_j = std::nan("");
  EXPECT_THROW(replan(pr, plan, p), std::invalid_argument);
  p.energy_left_j = 1e9;
  EXPECT_NO_THROW(replan(pr, plan, p));
}

}  // namespace
}  // namespace skyrelay::planner
