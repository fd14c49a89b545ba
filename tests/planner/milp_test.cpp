#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/planner/schedule.hpp"

namespace skyrelay::planner {
namespace {

// max-min over all (K+1)^N assignments (idle allowed).
double brute_force_r_min(const Eigen::MatrixXd& rate, double slot_s) {
  const int k_count = static_cast<int>(rate.rows()), n_count = static_cast<int>(rate.cols());
  std::vector<int> a(static_cast<std::size_t>(n_count), -1);
  double best = 0.0;
  for (;;) {
    best = std::max(best, delivered_bits(rate, a, slot_s).minCoeff());
    int i = 0;
    while (i < n_count && ++a[static_cast<std::size_t>(i)] == k_count)
      a[static_cast<std::size_t>(i++)] = -1;
    if (i == n_count) break;
  }
  return best;
}

Eigen::MatrixXd random_rates(Rng& rng, int k, int n, double zero_fraction) {
  Eigen::MatrixXd r(k, n);
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < n; ++j)
      r(i, j) = rng.uniform() < zero_fraction ? 0.0 : rng.uniform(0.2e6, 3e6);
  }
  return r;
}

TEST(Milp, MatchesBruteForceOnSmallInstances) {
  Rng rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 4 + trial % 4;  // N = 4..7, K = 3: at most 4^7 assignments
    const Eigen::MatrixXd rate = random_rates(rng, 3, n, trial % 3 == 0 ? 0.3 : 0.0);
    const double exact = brute_force_r_min(rate, 1.0);
    const ScheduleResult r = optimal_schedule_milp(rate, 1.0, {10.0, 1e-9});
    EXPECT_EQ(r.status, "optimal") << trial;
    EXPECT_NEAR(r.r_min_bits, exact, 1e-6 * std::max(exact, 1.0)) << trial;
    EXPECT_GE(r.upper_bound_bits, r.r_min_bits - 1e-6);
    EXPECT_GE(r.gap, -1e-12);
    EXPECT_EQ(r.method, "milp");
    ASSERT_EQ(r.served_gn.size(), static_cast<std::size_t>(n));
    EXPECT_NEAR(delivered_bits(rate, r.served_gn, 1.0).minCoeff(), r.r_min_bits, 1e-6);
  }
}

TEST(Milp, AgreesWithConstantRateFastPath) {
  Eigen::VectorXd per_gn(3);
  per_gn << 1.0e6, 2.5e6, 0.7e6;
  const int n = 11;
  const Eigen::MatrixXd rate = per_gn.replicate(1, n);
  const ScheduleResult fast = optimal_schedule_constant_rate(per_gn, n, 1.0);
  const ScheduleResult milp = optimal_schedule_milp(rate, 1.0, {10.0, 1e-9});
  EXPECT_NEAR(milp.r_min_bits, fast.r_min_bits, 1e-6);
  EXPECT_NEAR(milp.upper_bound_bits, fast.upper_bound_bits, 1e-3);
  // The dispatcher takes the fast path for constant rates.
  EXPECT_EQ(optimal_schedule(rate, 1.0).method, "exact-constant-rate");
}

TEST(Milp, GnWithoutUsableSlotGivesZeroWithoutBranchAndBound) {
  Eigen::MatrixXd rate = Eigen::MatrixXd::Constant(2, 5, 1e6);
  rate.row(1).setZero();
  rate(0, 0) = 2e6;  // not constant in time: the MILP path
  const ScheduleResult r = optimal_schedule(rate, 1.0);
  EXPECT_EQ(r.method, "milp");
  EXPECT_EQ(r.status, "optimal");
  EXPECT_DOUBLE_EQ(r.r_min_bits, 0.0);
  EXPECT_DOUBLE_EQ(r.upper_bound_bits, 0.0);
}

TEST(Milp, TimeLimitReportsIncumbentAndBound) {
  Rng rng(3);
  const Eigen::MatrixXd rate = random_rates(rng, 10, 120, 0.1);
  const ScheduleResult r = optimal_schedule_milp(rate, 1.0, {0.05, 1e-9});
  EXPECT_TRUE(r.status.rfind("optimal", 0) == 0 || r.status.rfind("time-limit", 0) == 0)
      << r.status;
  EXPECT_GT(r.r_min_bits, 0.0);
  EXPECT_GE(r.upper_bound_bits, r.r_min_bits);
  EXPECT_NEAR(r.gap, (r.upper_bound_bits - r.r_min_bits) / r.upper_bound_bits, 1e-12);
}

TEST(Milp, NodeLimitedSolveIsReproducible) {
  // The node limit, not the clock, ends the search: the same schedule every time.
  Rng rng(11);
  const Eigen::MatrixXd rate = random_rates(rng, 10, 200, 0.1);
  const MilpOptions opts{30.0, 1e-9, 5};
  const ScheduleResult a = optimal_schedule_milp(rate, 1.0, opts);
  const ScheduleResult b = optimal_schedule_milp(rate, 1.0, opts);
  EXPECT_TRUE(a.status.rfind("node-limit", 0) == 0 || a.status == "optimal") << a.status;
  EXPECT_EQ(a.served_gn, b.served_gn);
  EXPECT_EQ(a.r_min_bits, b.r_min_bits);
  EXPECT_GT(a.r_min_bits, 0.0);
}

TEST(Milp, TinyTimeLimitStillGivesAGoodSchedule) {
  // However little time CBC gets (a loaded machine, a short limit), the schedule is at
  // least the greedy max-min one: never the all-idle r = 0.
  Rng rng(5);
  const Eigen::MatrixXd rate = random_rates(rng, 10, 200, 0.1);
  const ScheduleResult quick = optimal_schedule_milp(rate, 1.0, {1e-6, 1e-9});
  const ScheduleResult good = optimal_schedule_milp(rate, 1.0, {5.0, 1e-3});
  EXPECT_GT(quick.r_min_bits, 0.0) << quick.status;
  EXPECT_GE(quick.r_min_bits, 0.8 * good.r_min_bits) << quick.status;
  EXPECT_LE(good.r_min_bits, good.upper_bound_bits * (1 + 1e-9));
}

}  // namespace
}  // namespace skyrelay::planner
