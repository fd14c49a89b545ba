#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "detail.hpp"
#include "planner_fixture.hpp"
#include "skyrelay/planner/sca.hpp"
#include "skyrelay/planner/trajectory.hpp"

namespace skyrelay::planner {
namespace {

TEST(Alg1, FastSearchFindsTheMaximumOfNearUnimodalFunctions) {
  for (int peak : {12, 57, 140, 199}) {
    auto f = [&](int n) {
      return 100.0 - std::abs(n - peak) * 0.7 + 0.05 * std::sin(3.0 * n);  // small ripples
    };
    std::map<int, double> fast, full;
    const int a = detail::search_slots(10, 200, NSearch::fast, f, fast);
    const int b = detail::search_slots(10, 200, NSearch::exhaustive, f, full);
    EXPECT_EQ(a, b) << peak;
    EXPECT_LT(fast.size(), 40u);
    EXPECT_EQ(full.size(), 191u);
  }
}

// The batched search asks for exactly the slot counts of a one-at-a-time search.
TEST(Alg1, BatchedSearchEvaluatesWhatTheOneAtATimeSearchDoes) {
  for (NSearch mode : {NSearch::fast, NSearch::exhaustive}) {
    for (int peak : {12, 57, 140, 199}) {
      auto f = [&](int n) { return 100.0 - std::abs(n - peak) * 0.7 + 0.05 * std::sin(3.0 * n); };
      std::vector<int> order;
      std::map<int, double> one, batched;
      const int a = detail::search_slots(
          10, 200, mode,
          [&](int n) {
            order.push_back(n);
            return f(n);
          },
          one);
      std::set<int> asked;
      const int b = detail::search_slots(
          10, 200, mode,
          [&](const std::vector<int>& ns) {
            std::vector<double> v;
            for (int n : ns) {
              EXPECT_TRUE(asked.insert(n).second) << "asked twice for " << n;
              v.push_back(f(n));
            }
            return v;
          },
          batched);
      EXPECT_EQ(a, b);
      EXPECT_EQ(one, batched);
      EXPECT_EQ(order.size(), one.size());  // no N twice
    }
  }
}

// Plans of any thread count are the same, bit for bit: slot counts are planned independently.
TEST(Alg1, ThreadCountDoesNotChangeThePlan) {
  const Problem pr = testing::small_fdr_problem();
  for (NSearch search : {NSearch::fast, NSearch::exhaustive}) {
    PlannerOptions o = testing::alg1_options(Init::best, search, 2, 3);
    o.threads = 1;
    const Plan ref = make_plan(pr, o);
    ASSERT_GT(ref.summary.r_min_bits, 0.0);
    for (int threads : {2, 4}) {
      o.threads = threads;
      const Plan p = make_plan(pr, o);
      const std::string what = to_string(search) + ", " + std::to_string(threads) + " threads";
      EXPECT_EQ(p.position_m, ref.position_m) << what;
      EXPECT_EQ(p.served_gn, ref.served_gn) << what;
      EXPECT_EQ(p.summary.r_min_bits, ref.summary.r_min_bits) << what;
      EXPECT_EQ(p.summary.slots, ref.summary.slots) << what;
      EXPECT_EQ(p.summary.init, ref.summary.init) << what;
      EXPECT_EQ(p.summary.sca_steps, ref.summary.sca_steps) << what;
      EXPECT_EQ(p.summary.schedule_status, ref.summary.schedule_status) << what;
      EXPECT_EQ(p.n_sweep_slots, ref.n_sweep_slots) << what;
      EXPECT_EQ(p.n_sweep_r_min_bits, ref.n_sweep_r_min_bits) << what;
      EXPECT_EQ(p.iterations_r_min_bits, ref.iterations_r_min_bits) << what;
      EXPECT_EQ(p.slot_power_w, ref.slot_power_w) << what;
    }
  }
  // The benchmark shapes search over N the same way.
  PlannerOptions b;
  b.algorithm = Algorithm::spiral;
  b.n_search = NSearch::exhaustive;
  b.threads = 1;
  const Plan one = make_plan(pr, b);
  b.threads = 3;
  const Plan three = make_plan(pr, b);
  EXPECT_EQ(three.position_m, one.position_m);
  EXPECT_EQ(three.served_gn, one.served_gn);
  EXPECT_EQ(three.n_sweep_r_min_bits, one.n_sweep_r_min_bits);
}

TEST(Alg1, NegativeThreadCountIsRejected) {
  PlannerOptions o = testing::alg1_options(Init::best, NSearch::fast, 1, 1);
  o.threads = -1;
  try {
    make_plan(testing::small_fdr_problem(), o);
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("threads"), std::string::npos) << e.what();
  }
}

// Another thread asks a multi-threaded search to stop: make_plan throws Cancelled. The
// check and the progress report run on the thread that called make_plan only.
TEST(Alg1, CancellationFromAnotherThreadStopsAMultiThreadedSearch) {
  const Problem pr = testing::small_fdr_problem(60.0);
  PlannerOptions o = testing::alg1_options(Init::best, NSearch::exhaustive, 3, 5);
  o.threads = 2;
  std::atomic<bool> stop{false};
  std::promise<void> started;
  std::atomic<bool> signalled{false};
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> foreign_calls{0};
  o.cancel = [&] {
    if (std::this_thread::get_id() != caller) ++foreign_calls;
    return stop.load();
  };
  o.progress = [&](const Progress&) {
    if (std::this_thread::get_id() != caller) ++foreign_calls;
    if (!signalled.exchange(true)) started.set_value();
    // Hold this thread until the flag is up, so the poll that follows sees it.
    while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  std::thread canceller([&] {
    started.get_future().wait();
    stop = true;
  });
  EXPECT_THROW(make_plan(pr, o), Cancelled);
  if (!signalled.exchange(true)) started.set_value();  // never reported: release the canceller
  canceller.join();
  EXPECT_EQ(foreign_calls.load(), 0);
}

// A failing item: the error of the first failing item in batch order, for any thread count.
TEST(Alg1, BatchRethrowsTheFirstFailingItemsError) {
  for (int threads : {1, 2, 4}) {
    std::mutex mu;
    std::set<std::size_t> ran;
    try {
      detail::run_batch(12, threads, {}, {}, [&](std::size_t i, const detail::BatchContext&) {
        {
          const std::lock_guard lock(mu);
          ran.insert(i);
        }
        if (i == 3 || i == 7) throw std::runtime_error("item " + std::to_string(i));
      });
      ADD_FAILURE() << "expected an error";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "item 3") << threads;
    }
    for (std::size_t i = 0; i <= 3; ++i) EXPECT_EQ(ran.count(i), 1u) << i;
  }
}

TEST(Alg1, ImprovesOnItsInitialTrajectoriesAndFillsTheTraces) {
  const Problem pr = testing::small_fdr_problem();
  PlannerOptions o = testing::alg1_options(Init::best, NSearch::exhaustive, 4, 6);
  const Plan p = make_plan(pr, o);
  EXPECT_EQ(p.summary.algorithm, "alg1");
  EXPECT_GT(p.summary.r_min_bits, 0.0);
  EXPECT_LE(p.summary.energy_j, pr.power.battery_j);
  EXPECT_EQ(trajectory_violation(pr, p.position_m, p.served_gn), "");
  ASSERT_FALSE(p.iterations_r_min_bits.empty());
  for (std::size_t i = 1; i < p.iterations_r_min_bits.size(); ++i) {
    EXPECT_GE(p.iterations_r_min_bits[i], p.iterations_r_min_bits[i - 1]);
  }
  EXPECT_NEAR(p.iterations_r_min_bits.back(), p.summary.r_min_bits, 1e-6);
  EXPECT_EQ(p.n_sweep_slots.size(),
            static_cast<std::size_t>(p.summary.max_slots - 2 + 1) -
                static_cast<std::size_t>(std::max(p.summary.min_slots, 2) - 2));
  // Never below its own initial trajectory with the optimal schedule (the guarantee;
  // init = best picks that one by a screening schedule) and, on this instance, not below
  // any other candidate at the chosen N either.
  bool named = false;
  for (Shape s : {Shape::hover, Shape::circle, Shape::rhombus, Shape::spiral}) {
    const Plan b = benchmark_plan(pr, s, p.summary.slots, ScheduleKind::optimal, o.milp);
    EXPECT_GE(p.summary.r_min_bits, b.summary.r_min_bits - 1e-6) << to_string(s);
    named = named || p.summary.init == to_string(s);
  }
  const Plan t = tour_plan(pr, p.summary.slots, ScheduleKind::optimal, o.milp);
  EXPECT_GE(p.summary.r_min_bits, t.summary.r_min_bits - 1e-6) << "tour";
  EXPECT_TRUE(named || p.summary.init == "tour" || p.summary.init == "hover_point")
      << p.summary.init;
  EXPECT_FALSE(p.summary.termination.empty());
  EXPECT_GE(p.summary.wall_time_s, 0.0);

  // The fast search reaches the exhaustive sweep's best N (or one as good).
  o.n_search = NSearch::fast;
  const Plan f = make_plan(pr, o);
  EXPECT_GE(f.summary.r_min_bits, 0.99 * p.summary.r_min_bits);
  EXPECT_LE(f.summary.candidates, p.summary.candidates);
}

TEST(Alg1, StartedFromTheTourNeverEndsBelowTheToursOwnRmin) {
  const Problem pr = testing::small_fdr_problem();
  const PlannerOptions o = testing::alg1_options(Init::tour, NSearch::fast, 2, 3);
  const Plan p = make_plan(pr, o);
  EXPECT_EQ(p.summary.init, "tour");
  EXPECT_GT(p.summary.r_min_bits, 0.0);
  EXPECT_EQ(trajectory_violation(pr, p.position_m, p.served_gn), "");
  // At every N the search tried, Algorithm 1 ends at or above the tour it started from.
  const Tour tour = make_tour(pr);
  ASSERT_FALSE(p.n_sweep_slots.empty());
  for (std::size_t i = 0; i < p.n_sweep_slots.size(); ++i) {
    const int n = p.n_sweep_slots[i];
    const Plan t = tour_plan(pr, tour, n, ScheduleKind::optimal, o.milp);
    EXPECT_GE(p.n_sweep_r_min_bits[i], t.summary.r_min_bits - 1e-6) << n;
  }
}

TEST(Alg1, ZengPlanStaysWithinTheBatteryUnderItsOwnModel) {
  const Problem pr = testing::small_zeng_problem();
  const PlannerOptions o = testing::alg1_options(Init::best, NSearch::fast, 2, 3);
  const Plan p = make_plan(pr, o);
  EXPECT_EQ(p.summary.algorithm, "alg1");
  EXPECT_GT(p.summary.r_min_bits, 0.0);
  EXPECT_LT(p.summary.min_slots, p.summary.max_slots);  // v_max = 30 m/s costs more than hover
  EXPECT_GE(p.summary.slots, p.summary.min_slots);
  EXPECT_LE(p.summary.slots, p.summary.max_slots);
  EXPECT_LE(p.summary.energy_j, pr.power.battery_j);
  EXPECT_EQ(trajectory_violation(pr, p.position_m, p.served_gn), "");
  // The plan is priced by Zeng's P(V) at each slot's speed, eq. (14).
  for (std::size_t n = 0; n < p.position_m.size(); ++n) {
    EXPECT_NEAR(p.slot_power_w[n],
                zeng_power_w(pr.power.zeng, p.slot_speed_mps[n]) + pr.power.payload_fixed_power_w +
                    pr.power.relay_power_factor * p.slot_relay_power_w[n],
                1e-9)
        << n;
  }
  ASSERT_FALSE(p.iterations_r_min_bits.empty());
  for (std::size_t i = 1; i < p.iterations_r_min_bits.size(); ++i) {
    EXPECT_GE(p.iterations_r_min_bits[i], p.iterations_r_min_bits[i - 1]);
  }
  const Plan hover = benchmark_plan(pr, Shape::hover, p.summary.slots, ScheduleKind::optimal);
  EXPECT_GE(p.summary.r_min_bits, hover.summary.r_min_bits - 1e-6);
}

TEST(Alg1, InfeasibleRequestsThrowPlanError) {
  PlannerOptions o;
  o.algorithm = Algorithm::alg1;
  Problem tiny = testing::small_fdr_problem(1.0);  // one hover slot: no flight fits
  try {
    make_plan(tiny, o);
    ADD_FAILURE() << "expected PlanError";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find("battery"), std::string::npos) << e.what();
  }
  Problem far = testing::small_fdr_problem();
  far.gn_world_m.push_back({370.0, -370.0, 0.0});
  far.area_side_m = 200.0;  // the area ends long before that GN's service region
  try {
    make_plan(far, o);
    ADD_FAILURE() << "expected PlanError";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find("GN 3"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("nan"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skyrelay::planner
