// The tour initial trajectory of Algorithm 1 (planner.init = tour): hover points, visiting
// order, and the N-slot flight within C1, C2, C4 and C6.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "planner_fixture.hpp"
#include "skyrelay/common/rng.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/planner/sca.hpp"
#include "skyrelay/planner/trajectory.hpp"

namespace skyrelay::planner {
namespace {

// The reference instance of bench/planner_bench.cpp: K = 10 GNs uniform in [-375, 375]^2
// (Rng seed 1), FDR A_n = 12, noise -84 dBm, 45 Wh. Some GNs are out of reach of every
// benchmark shape there.
Problem reference_problem() {
  Problem pr = testing::small_fdr_problem();
  pr.gn_world_m.clear();
  Rng rng(1);
  for (int k = 0; k < 10; ++k) {
    const double x = rng.uniform(-375.0, 375.0);
    const double y = rng.uniform(-375.0, 375.0);
    pr.gn_world_m.emplace_back(x, y, 0.0);
  }
  pr.power.battery_j = 45.0 * 3600.0;
  return pr;
}

Eigen::Vector3d above_bs(const Problem& pr) {
  return {pr.bs_world_m.x(), pr.bs_world_m.y(), pr.altitude_m};
}

double rate_at(const Problem& pr, int k, const Eigen::Vector2d& xy) {
  return radio::evaluate(pr.link, pr.gn_world_m[static_cast<std::size_t>(k)],
                         Eigen::Vector3d(xy.x(), xy.y(), pr.altitude_m), pr.bs_world_m)
      .rate_bps;
}

TEST(Tour, HoverPointIsTheBestPointOnTheSegmentFromTheBs) {
  const Problem pr = testing::small_fdr_problem();
  const Tour t = make_tour(pr);
  ASSERT_EQ(t.hover_m.size(), pr.gn_world_m.size());
  const Eigen::Vector2d bs = pr.bs_world_m.head<2>();
  for (int k = 0; k < static_cast<int>(pr.gn_world_m.size()); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const Eigen::Vector2d g = pr.gn_world_m[ku].head<2>();
    const Eigen::Vector2d h = t.hover_m[ku].head<2>();
    EXPECT_DOUBLE_EQ(t.hover_m[ku].z(), pr.altitude_m);
    // On the segment: collinear with BS -> GN, between the two.
    const Eigen::Vector2d d = g - bs;
    const double along = (h - bs).dot(d) / d.squaredNorm();
    EXPECT_NEAR(std::abs(d.x() * (h - bs).y() - d.y() * (h - bs).x()) / d.norm(), 0.0, 1e-9);
    EXPECT_GT(along, 0.0) << k;  // hovering above the BS would be far from the GN
    EXPECT_LT(along, 1.0) << k;  // and above the GN far from the BS
    const double r = rate_at(pr, k, h);
    EXPECT_DOUBLE_EQ(t.hover_rate_bps[ku], r);
    EXPECT_GT(r, 0.0) << k;
    // No point of a finer scan is noticeably better (the scan has 101 points).
    for (int i = 0; i <= 1000; ++i) {
      EXPECT_LE(rate_at(pr, k, bs + d * (i / 1000.0)), r * 1.001) << k << " " << i;
    }
  }
}

TEST(Tour, OrderVisitsEveryGnOnceWithNoImprovingTwoOptMove) {
  const Problem pr = reference_problem();
  const Tour t = make_tour(pr);
  std::vector<int> sorted = t.order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> all(pr.gn_world_m.size());
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(sorted, all);
  // The closed path BS -> h_order... -> BS, and 2-opt local optimality: reversing any run
  // of the order does not shorten it.
  const Eigen::Vector2d bs = pr.bs_world_m.head<2>();
  auto length = [&](const std::vector<int>& order) {
    double len = 0.0;
    Eigen::Vector2d at = bs;
    for (int k : order) {
      len += (t.hover_m[static_cast<std::size_t>(k)].head<2>() - at).norm();
      at = t.hover_m[static_cast<std::size_t>(k)].head<2>();
    }
    return len + (bs - at).norm();
  };
  EXPECT_NEAR(length(t.order), t.length_m, 1e-9);
  for (std::size_t i = 0; i < t.order.size(); ++i) {
    for (std::size_t j = i + 1; j < t.order.size(); ++j) {
      std::vector<int> o = t.order;
      std::reverse(o.begin() + static_cast<std::ptrdiff_t>(i),
                   o.begin() + static_cast<std::ptrdiff_t>(j) + 1);
      EXPECT_GE(length(o), t.length_m - 1e-6) << i << " " << j;
    }
  }
  // Deterministic.
  EXPECT_EQ(make_tour(pr).order, t.order);
}

TEST(Tour, TrajectoryIsClosedWithinSpeedAreaAndBatteryAndStopsAtEveryHoverPoint) {
  const Problem pr = testing::small_fdr_problem(200.0);  // room for the whole tour
  const Tour tour = make_tour(pr);
  const int n = 120;
  const TourTrajectory t = tour_trajectory(pr, tour, n);
  ASSERT_EQ(t.position_m.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(t.scale, 1.0);
  EXPECT_GT(t.speed_mps, 0.0);
  EXPECT_LE(t.speed_mps, pr.power.max_speed_mps);
  // C1 exactly where benchmark_trajectory puts it.
  EXPECT_EQ(t.position_m.front(), above_bs(pr));
  EXPECT_EQ(t.position_m.back(), above_bs(pr));
  EXPECT_EQ(t.position_m.front(),
            benchmark_trajectory(Shape::circle, n, 100.0, pr.bs_world_m.head<2>(), pr.altitude_m)
                .front());
  const double half = 0.5 * pr.area_side_m;
  for (const Eigen::Vector3d& q : t.position_m) {
    EXPECT_LE(std::abs(q.x()), half);
    EXPECT_LE(std::abs(q.y()), half);
    EXPECT_DOUBLE_EQ(q.z(), pr.altitude_m);
  }
  for (double v : slot_speeds_mps(t.position_m, pr.power.slot_s)) {
    EXPECT_LE(v, t.speed_mps * (1.0 + 1e-12));
  }
  // Every hover point is a waypoint, held for the slots allotted to its GN.
  ASSERT_EQ(t.hover_slots.size(), pr.gn_world_m.size());
  for (std::size_t k = 0; k < pr.gn_world_m.size(); ++k) {
    const auto held = std::count(t.position_m.begin(), t.position_m.end(), tour.hover_m[k]);
    EXPECT_GE(t.hover_slots[k], 1) << k;
    EXPECT_EQ(held, t.hover_slots[k]) << k;  // the three stops are far apart: none is shared
  }
  // Within the battery for the schedule it gets, and for Algorithm 1's checks.
  const Plan p = tour_plan(pr, tour, n, ScheduleKind::optimal);
  EXPECT_EQ(p.position_m, t.position_m);
  EXPECT_LE(p.summary.energy_j, pr.power.battery_j);
  EXPECT_EQ(trajectory_violation(pr, p.position_m, p.served_gn), "");
  EXPECT_EQ(p.summary.init, "tour");
  EXPECT_GT(p.summary.r_min_bits, 0.0);
}

TEST(Tour, HoverSlotsBalanceTheHoverBits) {
  const Problem pr = testing::small_fdr_problem(200.0);
  const Tour tour = make_tour(pr);
  const TourTrajectory t = tour_trajectory(pr, tour, 150);
  ASSERT_FALSE(t.position_m.empty());
  double min_bits = 1e300;
  for (std::size_t k = 0; k < tour.hover_rate_bps.size(); ++k) {
    min_bits = std::min(min_bits, t.hover_slots[k] * tour.hover_rate_bps[k]);
  }
  // Water-filling: the last slot each GN got was given while it had the fewest hover bits,
  // so without it no GN would be above the poorest; the worse link gets more slots.
  for (std::size_t k = 0; k < tour.hover_rate_bps.size(); ++k) {
    EXPECT_LE((t.hover_slots[k] - 1) * tour.hover_rate_bps[k], min_bits * (1.0 + 1e-12)) << k;
  }
  const auto worst = std::min_element(tour.hover_rate_bps.begin(), tour.hover_rate_bps.end()) -
                     tour.hover_rate_bps.begin();
  const auto best = std::max_element(tour.hover_rate_bps.begin(), tour.hover_rate_bps.end()) -
                    tour.hover_rate_bps.begin();
  EXPECT_GT(t.hover_slots[static_cast<std::size_t>(worst)],
            t.hover_slots[static_cast<std::size_t>(best)]);
}

TEST(Tour, SlowsDownAndThenShrinksTowardsTheBsAsTheBatteryTightens) {
  const Tour tour = make_tour(testing::small_fdr_problem());
  const int n = 60;
  const TourTrajectory roomy = tour_trajectory(testing::small_fdr_problem(250.0), tour, n);
  const TourTrajectory tighter = tour_trajectory(testing::small_fdr_problem(180.0), tour, n);
  const Problem tight = testing::small_fdr_problem(30.0);  // about 30 hover slots in all
  const TourTrajectory shrunk = tour_trajectory(tight, tour, 28);
  EXPECT_EQ(roomy.speed_mps, tight.power.max_speed_mps);
  EXPECT_EQ(roomy.scale, 1.0);
  EXPECT_LT(tighter.speed_mps, roomy.speed_mps);
  EXPECT_EQ(tighter.scale, 1.0);
  ASSERT_EQ(shrunk.position_m.size(), 28u);
  // The stops first move towards their reach points; only past them does the tour shrink.
  EXPECT_GT(shrunk.toward_reach, 0.0);
  EXPECT_GT(shrunk.scale, 0.0);
  EXPECT_TRUE(shrunk.scale == 1.0 || shrunk.toward_reach == 1.0);
  // Still a feasible start for the SCA with the schedule it gets.
  const Plan p = tour_plan(tight, tour, 28, ScheduleKind::optimal);
  EXPECT_EQ(trajectory_violation(tight, p.position_m, p.served_gn), "");
  EXPECT_LE(p.summary.energy_j, tight.power.battery_j);
  // More slots than the battery can hover: no tour, and the plan says why.
  EXPECT_TRUE(tour_trajectory(tight, tour, 31).position_m.empty());
  EXPECT_THROW(tour_plan(tight, tour, 31, ScheduleKind::optimal), PlanError);
}

TEST(Tour, FitsTheBatteryUnderTheKinematicPowerModelToo) {
  // The kinematic model also prices the accelerations of stopping at and leaving a stop.
  Problem pr = testing::small_fdr_problem(120.0);
  pr.power.model = PowerModelKind::kinematic;
  const Tour tour = make_tour(pr);
  for (int n : {40, 80, 115}) {
    const Plan p = tour_plan(pr, tour, n, ScheduleKind::optimal);
    EXPECT_LE(p.summary.energy_j, pr.power.battery_j) << n;
    EXPECT_EQ(trajectory_violation(pr, p.position_m, p.served_gn), "") << n;
    EXPECT_GT(p.summary.r_min_bits, 0.0) << n;
  }
}

TEST(Tour, ServesEveryGnOfTheReferenceLayoutWhereNoBenchmarkShapeCan) {
  const Problem pr = reference_problem();
  const int n = 112;  // Algorithm 1's choice on this layout
  const MilpOptions milp = PlannerOptions{}.milp;
  for (Shape s : {Shape::hover, Shape::circle, Shape::rhombus, Shape::spiral}) {
    const Plan b = benchmark_plan(pr, s, n, ScheduleKind::optimal, milp);
    EXPECT_EQ(b.summary.r_min_bits, 0.0) << to_string(s);
  }
  const Plan t = tour_plan(pr, n, ScheduleKind::optimal, milp);
  EXPECT_GT(t.summary.r_min_bits, 5e6);  // bits: several Mbit for every GN
  EXPECT_TRUE(t.summary.outage_gns.empty());
  EXPECT_EQ(trajectory_violation(pr, t.position_m, t.served_gn), "");
}

TEST(Alg1, BestStartsFromTheTourWhereNoBenchmarkShapeReachesEveryGn) {
  const PlannerOptions o = testing::alg1_options(Init::best, NSearch::fast, 1, 1);
  const Problem pr = reference_problem();
  const Plan p = make_plan(pr, o);
  EXPECT_EQ(p.summary.init, "tour");
  EXPECT_GT(p.summary.r_min_bits, 5e6);  // every shape alone gives 0 bits to some GN
  EXPECT_EQ(trajectory_violation(pr, p.position_m, p.served_gn), "");
}


TEST(Tour, ReachPointsKeepEveryGnServedWhereShrinkingTowardsTheBsWouldNot) {
  const Problem pr = testing::small_fdr_problem();
  const Tour tour = make_tour(pr);
  const double reach_snr = pr.link.params.snr_threshold * db_to_linear(kTourReachMarginDb);
  ASSERT_EQ(tour.reach_m.size(), pr.gn_world_m.size());
  for (std::size_t k = 0; k < tour.reach_m.size(); ++k) {
    const Eigen::Vector3d& g = pr.gn_world_m[k];
    const double snr = radio::evaluate(pr.link, g, tour.reach_m[k], pr.bs_world_m).snr;
    EXPECT_GE(snr, reach_snr * (1.0 - 1e-12)) << k;
    // Nearer the BS than the hover point, on the same segment.
    const Eigen::Vector2d bs = pr.bs_world_m.head<2>();
    EXPECT_LE((tour.reach_m[k].head<2>() - bs).norm(),
              (tour.hover_m[k].head<2>() - bs).norm() + 1e-9)
        << k;
  }
  // A battery that cannot fly the whole tour: the tour moves its stops towards the reach points,
  // so every GN still gets bits (r_min > 0).
  int moved = 0;
  for (double hover_slots : {80.0, 60.0, 45.0}) {
    Problem tight = testing::small_fdr_problem(hover_slots);
    tight.power.max_accel_mps2 = 2.0;
    const int n = static_cast<int>(0.9 * hover_slots);
    const TourTrajectory t = tour_trajectory(tight, tour, n);
    ASSERT_EQ(t.position_m.size(), static_cast<std::size_t>(n)) << hover_slots;
    if (t.scale < 1.0) continue;  // not even the reach points fit: shrunk, some GN may be lost
    moved += t.toward_reach > 0.0;
    const Plan p = tour_plan(tight, tour, n, ScheduleKind::optimal);
    EXPECT_EQ(trajectory_violation(tight, p.position_m, p.served_gn), "") << n;
    EXPECT_GT(p.summary.r_min_bits, 0.0) << n << " slots";
  }
  EXPECT_GT(moved, 0);  // the case this test is for occurred
}

}  // namespace
}  // namespace skyrelay::planner
