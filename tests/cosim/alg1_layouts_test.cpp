// Algorithm 1 at the defaults on 100 random layouts, against the same plan without the
// acceleration limit: the limit may cost a little, but never collapses the plan to r_min 0
// (issue: a tour that could not fit N slots left only hover, and a max-min objective with a zero
// rate has no gradient). Planned only: the kinematic playback of a plan is the plan.

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

planner::Plan plan_of(std::vector<std::string> sets) {
  const scenarios::Scenario s = scenarios::load_default_scenario(sets);
  planner::PlannerOptions o = scenarios::planner_options(s);
  o.threads = 0;
  return planner::make_plan(scenarios::planner_problem(s), o);
}

TEST(Alg1Layouts, AtTheDefaultsTheAccelerationLimitNeverCollapsesThePlan) {
#if defined(__SANITIZE_ADDRESS__)
  const int layouts = 3;  // the sanitizer build checks memory; the release build runs them all
#else
  const int layouts = 100;
#endif
  double ratio_sum = 0.0, worst = 1e300;
  int worst_seed = 0;
  for (int seed = 1; seed <= layouts; ++seed) {
    // 15 Wh keeps each plan under a second; every other key is the default (FDR with 12
    // antennas, K = 10 in 750 m x 750 m, -84 dBm, the vehicle's own power, a 2 m/s^2 limit).
    const std::vector<std::string> sets = {"seed=" + std::to_string(seed), "uav.battery_wh=15",
                                           "physics.engine=kinematic", "render.enabled=false"};
    std::vector<std::string> free = sets;
    free.push_back("uav.max_accel_mps2=none");
    const planner::Plan limited = plan_of(sets);
    const planner::Plan unlimited = plan_of(free);
    const double r = limited.summary.r_min_bits, u = unlimited.summary.r_min_bits;
    if (u > 0.0) {
      EXPECT_GT(r, 0.0) << "seed " << seed << ": " << limited.summary.termination;
      EXPECT_GE(r, 0.85 * u) << "seed " << seed << ": " << r << " of " << u << " bit";
      ratio_sum += r / u;
      if (r / u < worst) worst = r / u, worst_seed = seed;
    } else {
      ratio_sum += 1.0;
    }
    if (r == 0.0) {
      EXPECT_EQ(limited.summary.termination.find("converged"), std::string::npos)
          << "seed " << seed << ": a plan of r_min 0 says " << limited.summary.termination;
    }
  }
  const double mean = ratio_sum / layouts;
  std::cout << "r_min with the limit / without: mean " << mean << ", worst " << worst
            << " (seed " << worst_seed << ") over " << layouts << " layouts\n";
  EXPECT_GE(mean, 0.92);
}

}  // namespace
}  // namespace skyrelay::cosim
