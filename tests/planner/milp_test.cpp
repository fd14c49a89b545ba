#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>
#include <thread>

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

// Both say the schedule is proven within the requested gap: by branch and bound, or by the
// heuristic schedule meeting the LP bound before branch and bound was needed.
bool proven(const ScheduleResult& r) {
  return r.status == "optimal" || r.status == "optimal-within-gap";
}

TEST(Milp, MatchesBruteForceOnSmallInstances) {
  Rng rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 4 + trial % 4;  // N = 4..7, K = 3: at most 4^7 assignments
    const Eigen::MatrixXd rate = random_rates(rng, 3, n, trial % 3 == 0 ? 0.3 : 0.0);
    const double exact = brute_force_r_min(rate, 1.0);
    const ScheduleResult r = optimal_schedule_milp(rate, 1.0, {10.0, 1e-9});
    EXPECT_TRUE(proven(r)) << trial << " " << r.status;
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
  // Identical slots are the worst case for branch and bound without cuts (N = 11 takes 27k
  // nodes to prove); N = 8 keeps the proof quick while still needing a real search.
  const int n = 8;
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

TEST(Milp, TinyTimeLimitStillGivesTheHeuristicSchedule) {
  // However little time CBC gets (a loaded machine, a short limit), the schedule is at
  // least the heuristic one CBC starts from, and so at least the greedy one: never r = 0.
  Rng rng(5);
  const Eigen::MatrixXd rate = random_rates(rng, 10, 200, 0.1);
  const ScheduleResult quick = optimal_schedule_milp(rate, 1.0, {1e-6, 1e-9});
  const ScheduleResult start = lp_rounding_schedule(rate, 1.0);
  const ScheduleResult greedy = greedy_schedule(rate, 1.0);
  EXPECT_GT(greedy.r_min_bits, 0.0);
  EXPECT_GE(quick.r_min_bits, start.r_min_bits) << quick.status;
  EXPECT_GE(quick.r_min_bits, greedy.r_min_bits) << quick.status;
  EXPECT_LE(quick.r_min_bits, quick.upper_bound_bits * (1 + 1e-9));
}

TEST(Milp, LpRoundingIsNeverWorseThanGreedyAndWithinTheLpBound) {
  // Small instances with few slots per GN are where the rounded LP vertex is often worse
  // than greedy filling (about one case in twelve here), so the greedy start must be kept.
  for (int seed = 1; seed <= 4; ++seed) {
    for (int k = 2; k <= 6; ++k) {
      for (int n : {k + 1, 2 * k, 5 * k}) {
        for (double zeros : {0.0, 0.3, 0.6}) {
          Rng rng(static_cast<std::uint64_t>(seed));
          const Eigen::MatrixXd rate = random_rates(rng, k, n, zeros);
          const ScheduleResult greedy = greedy_schedule(rate, 2.0);
          const ScheduleResult lpr = lp_rounding_schedule(rate, 2.0);
          EXPECT_EQ(lpr.method, "lp-rounding");
          ASSERT_EQ(lpr.served_gn.size(), static_cast<std::size_t>(n));
          EXPECT_GE(lpr.r_min_bits, greedy.r_min_bits) << seed << " " << k << " " << n;
          EXPECT_LE(lpr.r_min_bits, lpr.upper_bound_bits * (1 + 1e-9)) << seed << " " << k;
          EXPECT_NEAR(lpr.r_min_bits, delivered_bits(rate, lpr.served_gn, 2.0).minCoeff(), 1e-6);
          // Only usable slots are assigned: the schedule is a point of the MILP (its start).
          for (int s = 0; s < n; ++s) {
            const int gn = lpr.served_gn[static_cast<std::size_t>(s)];
            if (gn >= 0) {
              EXPECT_GT(rate(gn, s), 0.0) << seed << " slot " << s;
            }
          }
        }
      }
    }
  }
}

TEST(Milp, LpRoundingScheduleIsLocallyOptimal) {
  // The local search stops only when no slot move and no swap of two slots' GNs raises
  // r_min; check that by trying every one of them.
  Rng rng(31);
  for (int trial = 0; trial < 8; ++trial) {
    const int k_count = 3 + trial % 4;
    const int n_count = 6 * k_count;
    const Eigen::MatrixXd rate = random_rates(rng, k_count, n_count, 0.2);
    const ScheduleResult lpr = lp_rounding_schedule(rate, 1.0);
    const double limit = lpr.r_min_bits * (1 + 1e-9) + 1e-9;
    std::vector<int> a = lpr.served_gn;
    for (int n = 0; n < n_count; ++n) {
      const int owner = a[static_cast<std::size_t>(n)];
      for (int k = -1; k < k_count; ++k) {
        if (k == owner || (k >= 0 && !(rate(k, n) > 0.0))) continue;
        a[static_cast<std::size_t>(n)] = k;
        EXPECT_LE(delivered_bits(rate, a, 1.0).minCoeff(), limit)
            << trial << ": slot " << n << " to GN " << k;
        a[static_cast<std::size_t>(n)] = owner;
      }
      for (int m = n + 1; m < n_count; ++m) {
        std::swap(a[static_cast<std::size_t>(n)], a[static_cast<std::size_t>(m)]);
        EXPECT_LE(delivered_bits(rate, a, 1.0).minCoeff(), limit)
            << trial << ": swap slots " << n << " and " << m;
        std::swap(a[static_cast<std::size_t>(n)], a[static_cast<std::size_t>(m)]);
      }
    }
  }
}

TEST(Milp, LpRoundingFindsTheSwapThatGreedyMisses) {
  // Greedy gives slot 0 to GN 0 (its best) and leaves GN 1 the poor slots 1 and 2:
  // r_min = 1.1. Swapping slots 0 and 1 gives GN 0 2 and GN 1 2.9 + 1: r_min = 2.
  Eigen::MatrixXd rate(2, 3);
  rate << 3.0, 2.0, 0.0,  //
      2.9, 0.1, 1.0;
  EXPECT_NEAR(greedy_schedule(rate, 1.0).r_min_bits, 1.1, 1e-12);
  const ScheduleResult lpr = lp_rounding_schedule(rate, 1.0);
  EXPECT_NEAR(lpr.r_min_bits, brute_force_r_min(rate, 1.0), 1e-12);
  EXPECT_NEAR(lpr.r_min_bits, 2.0, 1e-12);
}

TEST(Milp, LpRoundingClosesMoreThanHalfTheGreedyGap) {
  // K = 10, N = 30..140: the distance to the LP bound, summed over the instances, is less
  // than half the greedy schedule's (measured 0.46; 0.57 from the greedy start alone, 1 for
  // greedy itself). It is what lets CBC start close to the optimum.
  Rng rng(3);
  double greedy_gaps = 0.0;
  double gaps = 0.0;
  for (int trial = 0; trial < 12; ++trial) {
    const Eigen::MatrixXd rate = random_rates(rng, 10, 30 + 10 * trial, 0.1);
    const ScheduleResult greedy = greedy_schedule(rate, 1.0);
    const ScheduleResult lpr = lp_rounding_schedule(rate, 1.0);
    greedy_gaps += (lpr.upper_bound_bits - greedy.r_min_bits) / lpr.upper_bound_bits;
    gaps += lpr.gap;
  }
  EXPECT_LT(gaps, 0.5 * greedy_gaps) << gaps << " vs greedy " << greedy_gaps;
}

TEST(Milp, HeuristicWithinRequestedGapSkipsBranchAndBound) {
  Rng rng(9);
  const Eigen::MatrixXd rate = random_rates(rng, 10, 120, 0.1);
  const ScheduleResult start = lp_rounding_schedule(rate, 1.0);
  ASSERT_GT(start.gap, 0.0);
  // A requested gap just above the heuristic's: no branch and bound, the gap is reported.
  const MilpOptions loose{30.0, start.gap * 1.01, 0};
  const ScheduleResult r = optimal_schedule_milp(rate, 1.0, loose);
  EXPECT_EQ(r.status, "optimal-within-gap");
  EXPECT_EQ(r.method, "milp");
  EXPECT_LE(r.gap, loose.relative_gap);
  EXPECT_NEAR(r.gap, (r.upper_bound_bits - r.r_min_bits) / r.upper_bound_bits, 1e-12);
  EXPECT_EQ(r.served_gn, start.served_gn);
  EXPECT_DOUBLE_EQ(r.upper_bound_bits, start.upper_bound_bits);
  // Just below it: CBC runs, and returns nothing worse than its start.
  const ScheduleResult tight = optimal_schedule_milp(rate, 1.0, {30.0, start.gap * 0.99, 20});
  EXPECT_NE(tight.status, "optimal-within-gap");
  EXPECT_GE(tight.r_min_bits, start.r_min_bits);
}

TEST(Milp, SolvesAreDeterministic) {
  // Same input, same schedule, bound and status: on any machine, since nothing but the
  // (here unreachable) time limit depends on the clock.
  Rng rng(17);
  const Eigen::MatrixXd rate = random_rates(rng, 10, 150, 0.2);
  const MilpOptions opts{30.0, 1e-3, 20};
  const ScheduleResult a = optimal_schedule_milp(rate, 1.0, opts);
  const ScheduleResult b = optimal_schedule_milp(rate, 1.0, opts);
  EXPECT_EQ(a.served_gn, b.served_gn);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.upper_bound_bits, b.upper_bound_bits);
  EXPECT_EQ(lp_rounding_schedule(rate, 1.0).served_gn, lp_rounding_schedule(rate, 1.0).served_gn);
}

TEST(Milp, SolvesInParallelThreadsMatchSerialSolves) {
  // Sweeps solve PA.2 in several worker threads. CBC's command-line driver keeps global
  // parser state, so unguarded concurrent solves swap parameters (here: node limits).
  Rng rng(23);
  const Eigen::MatrixXd rate_a = random_rates(rng, 5, 30, 0.2);
  const Eigen::MatrixXd rate_b = random_rates(rng, 4, 24, 0.1);
  const MilpOptions opts_a{30.0, 0.0, 40}, opts_b{30.0, 0.0, 1};
  const ScheduleResult serial_a = optimal_schedule_milp(rate_a, 1.0, opts_a);
  const ScheduleResult serial_b = optimal_schedule_milp(rate_b, 1.0, opts_b);
  ASSERT_NE(serial_a.status, "optimal-within-gap");  // branch and bound must run
  ASSERT_NE(serial_b.status, "optimal-within-gap");
  std::vector<ScheduleResult> got_a(150), got_b(150);
  // CBC reports mixed-up arguments on stdout ("No match for 0 - ? for list of commands").
  ::testing::internal::CaptureStdout();
  std::thread ta([&] {
    for (auto& r : got_a) r = optimal_schedule_milp(rate_a, 1.0, opts_a);
  });
  std::thread tb([&] {
    for (auto& r : got_b) r = optimal_schedule_milp(rate_b, 1.0, opts_b);
  });
  ta.join();
  tb.join();
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(out.find("No match"), std::string::npos) << out.substr(0, 400);
  EXPECT_EQ(out.find("illegal"), std::string::npos) << out.substr(0, 400);
  for (const auto& r : got_a) EXPECT_EQ(r.served_gn, serial_a.served_gn);
  for (const auto& r : got_b) EXPECT_EQ(r.served_gn, serial_b.served_gn);
}

TEST(Milp, NeverWorseThanItsHeuristicStart) {
  Rng rng(23);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::MatrixXd rate = random_rates(rng, 4 + 2 * trial, 30 + 20 * trial, 0.15);
    const ScheduleResult start = lp_rounding_schedule(rate, 1.0);
    for (int nodes : {1, 20}) {
      const ScheduleResult r = optimal_schedule_milp(rate, 1.0, {30.0, 1e-9, nodes});
      EXPECT_GE(r.r_min_bits, start.r_min_bits) << trial << " " << r.status;
      EXPECT_LE(r.r_min_bits, r.upper_bound_bits * (1 + 1e-9));
    }
  }
}

TEST(Milp, GreedyAndLpRoundingHandleAGnWithoutUsableSlot) {
  Eigen::MatrixXd rate = Eigen::MatrixXd::Constant(3, 6, 1e6);
  rate.row(2).setZero();
  rate(0, 1) = 2e6;
  const ScheduleResult lpr = lp_rounding_schedule(rate, 1.0);
  EXPECT_EQ(lpr.r_min_bits, 0.0);
  EXPECT_EQ(lpr.upper_bound_bits, 0.0);
  EXPECT_EQ(std::count(lpr.served_gn.begin(), lpr.served_gn.end(), 2), 0);
  const ScheduleResult greedy = greedy_schedule(rate, 1.0);
  EXPECT_EQ(greedy.r_min_bits, 0.0);
  EXPECT_EQ(std::count(greedy.served_gn.begin(), greedy.served_gn.end(), -1), 0);
}

}  // namespace
}  // namespace skyrelay::planner
