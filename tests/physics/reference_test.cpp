// The flyable reference through the planner's slot waypoints.

#include "skyrelay/physics/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "skyrelay/common/rng.hpp"

namespace sp = skyrelay::physics;
using Eigen::Vector3d;

TEST(Reference, ReferenceHoverHasZeroVelocity) {
  const Vector3d q(12.5, -3.25, 100.0);
  const sp::Reference ref(std::vector<Vector3d>(30, q), 1.0, 5.0);
  EXPECT_DOUBLE_EQ(ref.duration_s(), 29.0);  // no stretching needed
  for (double t = -1.0; t < 31.0; t += 0.0137) {
    const auto s = ref.sample(t);
    EXPECT_EQ(s.p_world_m, q) << "t = " << t;
    EXPECT_EQ(s.v_world_mps, Vector3d::Zero()) << "t = " << t;
    EXPECT_EQ(s.a_world_mps2, Vector3d::Zero()) << "t = " << t;
  }
}

TEST(Reference, ReferenceAccelerationWithinLimit) {
  // Slot waypoints up to 17 m/s apart (the paper's v_max) in random directions: far more than
  // the limit would allow if passed on time.
  skyrelay::Rng rng(42);
  std::vector<Vector3d> q{Vector3d(0, 0, 100)};
  for (int n = 1; n < 40; ++n) {
    const double heading = rng.uniform(0.0, 6.283185307179586);
    const double step = rng.uniform(0.0, 17.2);
    q.push_back(q.back() + step * Vector3d(std::cos(heading), std::sin(heading), 0.0));
  }
  const double a_max = 4.0;
  const sp::Reference ref(q, 1.0, a_max);
  EXPECT_GT(ref.duration_s(), ref.planned_duration_s());  // it had to stretch
  EXPECT_LE(ref.peak_accel_mps2(), a_max * (1.0 + 1e-9));
  double peak = 0.0;
  for (double t = 0.0; t <= ref.duration_s(); t += 1e-3) {
    peak = std::max(peak, ref.sample(t).a_world_mps2.norm());
  }
  EXPECT_LE(peak, a_max * (1.0 + 1e-9));
  EXPECT_GT(peak, 0.9 * a_max);  // and it is not needlessly timid
}

TEST(Reference, PassesEveryWaypointAtItsKnotTimeAndClosesTheLoop) {
  std::vector<Vector3d> q;
  for (int n = 0; n < 20; ++n) q.emplace_back(10.0 * n, 5.0 * std::sin(0.3 * n), 100.0);
  const sp::Reference ref(q, 1.0, 5.0);
  const auto& times = ref.waypoint_times_s();
  ASSERT_EQ(times.size(), q.size() + 1);  // closing knot back to q[0] appended
  for (std::size_t n = 0; n < q.size(); ++n) {
    EXPECT_NEAR((ref.sample(times[n]).p_world_m - q[n]).norm(), 0.0, 1e-9) << n;
    if (n > 0) {
      EXPECT_GE(times[n] - times[n - 1], 1.0 - 1e-12);  // only ever slowed down
    }
  }
  const auto end = ref.sample(ref.duration_s() - 1e-9);
  EXPECT_NEAR((end.p_world_m - q[0]).norm(), 0.0, 1e-6);
  EXPECT_NEAR(end.v_world_mps.norm(), 0.0, 1e-6);
  EXPECT_NEAR(ref.sample(1e-9).v_world_mps.norm(), 0.0, 1e-6);  // starts at rest
  // C2 into the holds: no step in acceleration (commanded attitude) at either end.
  EXPECT_NEAR(ref.sample(1e-9).a_world_mps2.norm(), 0.0, 1e-6);
  EXPECT_NEAR(end.a_world_mps2.norm(), 0.0, 1e-6);
}

TEST(Reference, GentlePlanKeepsItsSlotTimingBetweenTakeOffAndLanding) {
  // 2 m per 1 s slot on a big circle: flyable as timed, so every interior slot keeps exactly its
  // 1 s. Leaving rest and coming back to rest at 2 m/s without overshooting the plan's speed
  // takes twice as long: the first and last slot get 2 s.
  std::vector<Vector3d> q;
  const int n_slots = 60;
  const double radius = 2.0 * n_slots / (2.0 * 3.141592653589793);
  for (int n = 0; n < n_slots; ++n) {
    const double th = 2.0 * 3.141592653589793 * n / n_slots;
    q.emplace_back(radius * std::cos(th), radius * std::sin(th), 100.0);
  }
  const sp::Reference ref(q, 1.0, 5.0);
  const auto& t = ref.waypoint_times_s();
  ASSERT_EQ(t.size(), 61u);
  EXPECT_NEAR(t[1], 2.0, 1e-12);
  for (std::size_t n = 2; n < t.size() - 1; ++n) EXPECT_NEAR(t[n] - t[n - 1], 1.0, 1e-12) << n;
  EXPECT_NEAR(ref.duration_s(), 62.0, 1e-12);
  double v_max = 0.0;
  for (double s = 0.0; s < ref.duration_s(); s += 0.01) {
    v_max = std::max(v_max, ref.sample(s).v_world_mps.norm());
  }
  EXPECT_LT(v_max, 2.0 * 1.01);
}

TEST(Reference, ShortMovesBetweenHoveringSlotsKeepTheirSlots) {
  // What Algorithm 1 leaves where every node is in reach: hover, a move of up to 1.6 m in one
  // slot, hover again. Each such step is within the planner's limit (2 m/s^2 as a second
  // difference of 1 s slots) and the spline meets 4 m/s^2 through it as timed, so every slot
  // after take-off and before landing keeps its 1 s.
  std::vector<Vector3d> q(4, Vector3d(0, 0, 100));
  for (const double step_m : {0.3, 0.9, 1.5, 1.6, 1.2, 0.6}) {
    for (int n = 0; n < 4; ++n) q.push_back(q.back() + (n == 0 ? step_m : 0.0) * Vector3d::UnitX());
  }
  for (int n = 0; n < 8; ++n) q.push_back(q.back() - 0.8 * Vector3d::UnitX());  // cruise back
  q.push_back(q.front());
  const double a_max = 4.0;
  const sp::Reference ref(q, 1.0, a_max);
  const auto& t = ref.waypoint_times_s();
  ASSERT_EQ(t.size(), q.size());
  for (std::size_t n = 2; n + 1 < t.size(); ++n) {
    EXPECT_NEAR(t[n] - t[n - 1], 1.0, 1e-12) << "slot " << n;
  }
  EXPECT_LE(ref.duration_s(), ref.planned_duration_s() + 2.0);  // first and last slot only
  double peak = 0.0;
  for (double s = 0.0; s <= ref.duration_s(); s += 1e-3) {
    peak = std::max(peak, ref.sample(s).a_world_mps2.norm());
  }
  EXPECT_LE(peak, a_max * (1.0 + 1e-9));
}

TEST(Reference, OpenReferenceEndsAtRestAtItsLastWaypointAndHoldsIt) {
  const Vector3d a(0.0, 0.0, 100.0), b(3.0, -4.0, 100.0);
  const sp::Reference ref = sp::Reference::open({a, b}, 1.0, 4.0);
  ASSERT_EQ(ref.waypoints_world_m().size(), 2u);  // no closing waypoint
  EXPECT_GT(ref.duration_s(), 1.0);               // 5 m rest to rest is not flyable in 1 s
  EXPECT_LE(ref.peak_accel_mps2(), 4.0 * (1.0 + 1e-9));
  EXPECT_EQ(ref.sample(0.0).p_world_m, a);
  const auto end = ref.sample(ref.duration_s() * (1.0 - 1e-9));
  EXPECT_NEAR((end.p_world_m - b).norm(), 0.0, 1e-6);
  EXPECT_NEAR(end.v_world_mps.norm(), 0.0, 1e-6);
  for (double t : {ref.duration_s(), ref.duration_s() + 10.0}) {
    const auto s = ref.sample(t);
    EXPECT_EQ(s.p_world_m, b);
    EXPECT_EQ(s.v_world_mps, Vector3d::Zero());
  }
  // The loop of the same waypoints returns to a.
  const sp::Reference loop({a, b}, 1.0, 4.0);
  EXPECT_EQ(loop.sample(loop.duration_s() + 1.0).p_world_m, a);
}

TEST(Reference, FromStateContinuesAMovingReferenceSmoothlyAndEndsAtRest) {
  // A reference in mid-flight, replaced at t0 by one through new waypoints from its state.
  const sp::Reference old({{0, 0, 100}, {10, 0, 100}, {20, 5, 100}, {30, 10, 100}, {0, 0, 100}},
                          1.0, 4.0);
  const double t0 = 1.5;
  const sp::ReferenceSample s0 = old.sample(t0);
  ASSERT_GT(s0.v_world_mps.norm(), 1.0);
  const std::vector<Eigen::Vector3d> w = {{18, 8, 100}, {12, 12, 100}, {0, 0, 100}};
  const sp::Reference ref = sp::Reference::from_state(s0, w, 1.0, 4.0);
  for (double t : {-1.0, 0.0, 1e-9}) {
    const sp::ReferenceSample s = ref.sample(t);
    EXPECT_LT((s.p_world_m - s0.p_world_m).norm(), 1e-6) << t;
    EXPECT_LT((s.v_world_mps - s0.v_world_mps).norm(), 1e-6) << t;
    EXPECT_LT((s.a_world_mps2 - s0.a_world_mps2).norm(), 1e-5) << t;
  }
  // Through every new waypoint, at rest at the last one.
  ASSERT_EQ(ref.waypoint_times_s().size(), w.size() + 1);
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_LT((ref.sample(ref.waypoint_times_s()[i + 1]).p_world_m - w[i]).norm(), 1e-6) << i;
  }
  const sp::ReferenceSample end = ref.sample(ref.duration_s() + 1.0);
  EXPECT_EQ(end.p_world_m, w.back());
  EXPECT_EQ(end.v_world_mps, Eigen::Vector3d::Zero());
  EXPECT_LT(ref.sample(ref.duration_s() - 1e-9).v_world_mps.norm(), 1e-6);
  EXPECT_LE(ref.peak_accel_mps2(), 4.0 * (1.0 + 1e-9));
  sp::ReferenceSample bad = s0;
  bad.v_world_mps.x() = std::nan("");
  EXPECT_THROW(sp::Reference::from_state(bad, w, 1.0, 4.0), std::invalid_argument);
}
