#include "skyrelay/planner/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "planner_fixture.hpp"
#include "skyrelay/common/units.hpp"

namespace skyrelay::planner {
namespace {

const Eigen::Vector2d kOrigin(0.0, 0.0);

TEST(Trajectory, ClosedAtTheBsAndEquallySpaced) {
  for (Shape s : {Shape::circle, Shape::rhombus, Shape::spiral}) {
    const int n = 61;
    const auto q = benchmark_trajectory(s, n, 200.0, kOrigin, 100.0);
    ASSERT_EQ(q.size(), static_cast<std::size_t>(n));
    EXPECT_NEAR(q.front().head<2>().norm(), 0.0, 1e-12) << to_string(s);
    EXPECT_NEAR((q.front() - q.back()).norm(), 0.0, 1e-12);
    const double step = benchmark_path_length_m(s, 200.0, kOrigin) / (n - 1);
    const auto v = slot_speeds_mps(q, 1.0);
    EXPECT_DOUBLE_EQ(v[0], 0.0);
    for (int i = 1; i < n; ++i) {
      EXPECT_LE(v[static_cast<std::size_t>(i)], step + 1e-9) << to_string(s) << " " << i;
      EXPECT_GT(v[static_cast<std::size_t>(i)], 0.5 * step) << to_string(s) << " " << i;
      EXPECT_DOUBLE_EQ(q[static_cast<std::size_t>(i)].z(), 100.0);
    }
  }
}

TEST(Trajectory, ShapesHaveThePapersGeometry) {
  const double r = 375.0;  // L/2 for L = 750 m
  EXPECT_NEAR(benchmark_path_length_m(Shape::circle, r, kOrigin), 2 * r + 2 * kPi * r, 1e-2);
  EXPECT_NEAR(benchmark_path_length_m(Shape::rhombus, r, kOrigin), 2 * r + 4 * std::sqrt(2.0) * r,
              1e-9);
  // Spiral r = L theta / (12 pi) is size R = L/6: length of one turn plus the way back.
  const double a = 750.0 / (12 * kPi), th = 2 * kPi;
  const double arc = 0.5 * a * (th * std::sqrt(1 + th * th) + std::asinh(th));
  EXPECT_NEAR(benchmark_path_length_m(Shape::spiral, 125.0, kOrigin), arc + 125.0, 1e-2);
  const auto circle = benchmark_trajectory(Shape::circle, 400, r, kOrigin, 100.0);
  const auto rhombus = benchmark_trajectory(Shape::rhombus, 400, r, kOrigin, 100.0);
  double max_r = 0.0, max_l1 = 0.0;
  for (std::size_t i = 0; i < circle.size(); ++i) {
    max_r = std::max(max_r, circle[i].head<2>().norm());
    EXPECT_LE(circle[i].head<2>().norm(), r + 1e-9);
    EXPECT_LE(rhombus[i].head<2>().lpNorm<1>(), r + 1e-9);  // inside the rhombus |x|+|y| <= R
    max_l1 = std::max(max_l1, rhombus[i].head<2>().lpNorm<1>());
  }
  EXPECT_NEAR(max_r, r, 1e-3);
  EXPECT_NEAR(max_l1, r, 1e-3);
  // Counter-clockwise: a quarter of the way round the circle the UAV is at y > 0.
  const auto c = benchmark_trajectory(Shape::circle, 101, r, kOrigin, 100.0);
  EXPECT_GT(c[30].y(), 0.0);
}

TEST(Trajectory, BenchmarkShapesKeepTheAccelerationLimitAtEveryWaypoint) {
  // Under uav.max_accel_mps2 every waypoint's second difference stays within the limit, also at
  // the rhombus's corners, where the polyline turns the velocity at once: without the corner
  // cap for that step they reached 2.56 m/s^2 of 2 (a 135 degree corner passed at 0.77 m/s).
  const FlightLimits limits{17.2, 2.0, 1.0};
  for (Shape s : {Shape::circle, Shape::rhombus, Shape::spiral}) {
    for (const double size_m : {40.0, 75.0, 150.0, 375.0}) {
      // From about the fastest flyable N to several times it (small shapes are limited by their
      // corners, large ones by v_max).
      const double length_m = benchmark_path_length_m(s, size_m, kOrigin);
      int flown = 0;
      for (const double slack : {1.2, 2.0, 3.5, 5.0, 8.0}) {
        const int slots = static_cast<int>(std::ceil(slack * length_m / limits.max_speed_mps)) + 12;
        const auto q = benchmark_trajectory(s, slots, size_m, kOrigin, 100.0, limits);
        if (q.empty()) continue;  // not flyable in that many slots
        ++flown;
        const std::vector<double> a = slot_accelerations_mps2(q, limits.slot_s);
        for (std::size_t n = 0; n < a.size(); ++n) {
          EXPECT_LE(a[n], limits.max_accel_mps2 * (1.0 + 1e-9))
              << to_string(s) << " R " << size_m << " N " << slots << " waypoint " << n;
        }
      }
      EXPECT_GE(flown, 2) << to_string(s) << " R " << size_m;
    }
  }
}

TEST(Trajectory, SizeSpendsTheBatteryExactly) {
  const Problem pr = testing::small_fdr_problem();
  const int n = 20;
  for (Shape s : {Shape::circle, Shape::rhombus, Shape::spiral}) {
    const double size = battery_exact_size_m(pr, s, n);
    ASSERT_GT(size, 0.0) << to_string(s);
    ASSERT_LT(size, 0.5 * pr.area_side_m) << to_string(s);
    auto energy = [&](double r) {
      double e = 0.0;
      for (double v :
           slot_speeds_mps(benchmark_trajectory(s, n, r, pr.bs_world_m.head<2>(), 100.0), 1.0)) {
        e += slot_power_w(pr.power, v, pr.link.fdr.relay_max_power_w);
      }
      return e;
    };
    EXPECT_LE(energy(size), pr.power.battery_j);
    EXPECT_GT(energy(size + 0.01), pr.power.battery_j);
    const Plan p = benchmark_plan(pr, s, n, ScheduleKind::benchmark);
    EXPECT_LE(p.summary.energy_j, pr.power.battery_j);
    EXPECT_GT(p.summary.energy_j, pr.power.battery_j - 1.0);
  }
  // Hover fits only up to N_max.
  EXPECT_GE(battery_exact_size_m(pr, Shape::hover, 30), 0.0);
  EXPECT_LT(battery_exact_size_m(pr, Shape::hover, 31), 0.0);
  EXPECT_THROW(benchmark_plan(pr, Shape::circle, 31, ScheduleKind::benchmark), PlanError);
}

TEST(Trajectory, MakePlanSearchesSlotsForEachShape) {
  const Problem pr = testing::small_fdr_problem();
  for (Algorithm a : {Algorithm::circle, Algorithm::rhombus, Algorithm::spiral}) {
    for (ScheduleKind s : {ScheduleKind::benchmark, ScheduleKind::optimal}) {
      PlannerOptions o;
      o.algorithm = a;
      o.schedule = s;
      o.n_search = NSearch::exhaustive;
      const Plan p = make_plan(pr, o);
      EXPECT_EQ(p.summary.algorithm, to_string(a));
      EXPECT_LE(p.summary.energy_j, pr.power.battery_j);
      ASSERT_FALSE(p.n_sweep_slots.empty());
      EXPECT_EQ(p.n_sweep_slots.size(), p.n_sweep_r_min_bits.size());
      EXPECT_DOUBLE_EQ(p.summary.r_min_bits,
                       *std::max_element(p.n_sweep_r_min_bits.begin(), p.n_sweep_r_min_bits.end()));
      EXPECT_EQ(p.position_m.size(), static_cast<std::size_t>(p.summary.slots));
      for (double v : p.slot_speed_mps) EXPECT_LE(v, pr.power.max_speed_mps + 1e-9);
    }
  }
}

}  // namespace
}  // namespace skyrelay::planner
