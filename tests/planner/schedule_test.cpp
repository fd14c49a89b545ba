#include "skyrelay/planner/schedule.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "skyrelay/common/rng.hpp"

namespace skyrelay::planner {
namespace {

// Max over all slot counts n_k >= 0 with sum n_k <= N of min_k n_k R_k.
double brute_force_constant_rate(const Eigen::VectorXd& rate, int slots) {
  const int k_count = static_cast<int>(rate.size());
  std::vector<int> n(static_cast<std::size_t>(k_count), 0);
  double best = 0.0;
  std::function<void(int, int)> rec = [&](int k, int left) {
    if (k == k_count) {
      double v = 1e300;
      for (int i = 0; i < k_count; ++i) v = std::min(v, n[static_cast<std::size_t>(i)] * rate[i]);
      best = std::max(best, v);
      return;
    }
    for (int c = 0; c <= left; ++c) {
      n[static_cast<std::size_t>(k)] = c;
      rec(k + 1, left - c);
    }
  };
  rec(0, slots);
  return best;
}

TEST(Schedule, ConstantRateScheduleIsOptimalAgainstBruteForce) {
  Rng rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const int k_count = 2 + static_cast<int>(rng.uniform() * 3);  // 2..4
    const int slots = 1 + static_cast<int>(rng.uniform() * 14);   // 1..14
    Eigen::VectorXd rate(k_count);
    for (int k = 0; k < k_count; ++k) rate[k] = rng.uniform(0.5e6, 8e6);
    const ScheduleResult r = optimal_schedule_constant_rate(rate, slots, 1.0);
    ASSERT_EQ(static_cast<int>(r.served_gn.size()), slots);
    EXPECT_NEAR(r.r_min_bits, brute_force_constant_rate(rate, slots), 1e-6)
        << "trial " << trial << " K=" << k_count << " N=" << slots;
    EXPECT_LE(r.r_min_bits, r.upper_bound_bits * (1 + 1e-12));
  }
}

TEST(Schedule, ConstantRateBoundIsLpRelaxation) {
  Eigen::VectorXd rate(2);
  rate << 1e6, 3e6;
  // n1 + n2 = 8, n1 * 1 = n2 * 3 -> n1 = 6: bound = 6 Mbit, integer optimum also 6.
  const ScheduleResult r = optimal_schedule_constant_rate(rate, 8, 1.0);
  EXPECT_NEAR(r.upper_bound_bits, 6e6, 1e-6);
  EXPECT_NEAR(r.r_min_bits, 6e6, 1e-6);
  EXPECT_NEAR(r.gap, 0.0, 1e-12);
}

TEST(Schedule, OutageGnGetsNoSlots) {
  Eigen::VectorXd rate(3);
  rate << 2e6, 0.0, 1e6;
  const ScheduleResult r = optimal_schedule_constant_rate(rate, 9, 1.0);
  EXPECT_EQ(std::count(r.served_gn.begin(), r.served_gn.end(), 1), 0);
  EXPECT_EQ(r.r_min_bits, 0.0);
  EXPECT_EQ(r.upper_bound_bits, 0.0);
  // The other two still share the slots fairly: 3 and 6 slots give 6 Mbit each.
  EXPECT_NEAR(r.gn_bits[0], 6e6, 1e-6);
  EXPECT_NEAR(r.gn_bits[2], 6e6, 1e-6);
}

TEST(Schedule, BenchmarkGivesFloorNOverKSlotsNearestFirst) {
  const std::vector<Eigen::Vector3d> gn{{300, 0, 0}, {10, 0, 0}, {100, 0, 0}};
  const std::vector<Eigen::Vector3d> q(11, Eigen::Vector3d(0, 0, 100));
  const Eigen::MatrixXd rate = Eigen::MatrixXd::Constant(3, 11, 1e6);
  const ScheduleResult r = benchmark_schedule(q, gn, rate, 1.0);
  const std::vector<int> expected{1, 1, 1, 2, 2, 2, 0, 0, 0, -1, -1};
  EXPECT_EQ(r.served_gn, expected);
  EXPECT_NEAR(r.r_min_bits, 3e6, 1e-6);
}

TEST(Schedule, BenchmarkFollowsTheUavAlongItsPath) {
  // The UAV moves from x = 0 to x = 300: the second block picks the GN nearest to
  // where the UAV is then, not to the start.
  const std::vector<Eigen::Vector3d> gn{{0, 0, 0}, {150, 0, 0}, {300, 0, 0}};
  std::vector<Eigen::Vector3d> q;
  for (int n = 0; n < 6; ++n) q.emplace_back(n < 2 ? 0.0 : 300.0, 0, 100);
  const Eigen::MatrixXd rate = Eigen::MatrixXd::Constant(3, 6, 1e6);
  const ScheduleResult r = benchmark_schedule(q, gn, rate, 1.0);
  const std::vector<int> expected{0, 0, 2, 2, 1, 1};
  EXPECT_EQ(r.served_gn, expected);
}

TEST(Schedule, DeliveredBitsSumServedSlots) {
  Eigen::MatrixXd rate(2, 3);
  rate << 1, 2, 3, 4, 5, 6;
  const Eigen::VectorXd b = delivered_bits(rate, {0, 1, -1}, 2.0);
  EXPECT_DOUBLE_EQ(b[0], 2.0);
  EXPECT_DOUBLE_EQ(b[1], 10.0);
}

TEST(Schedule, DispatchUsesFastPathForConstantRates) {
  const Eigen::MatrixXd rate = Eigen::MatrixXd::Constant(3, 10, 2e6);
  const ScheduleResult r = optimal_schedule(rate, 1.0);
  EXPECT_EQ(r.method, "exact-constant-rate");
  EXPECT_NEAR(r.r_min_bits, 6e6, 1e-6);
}

}  // namespace
}  // namespace skyrelay::planner
