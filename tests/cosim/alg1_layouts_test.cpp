// Algorithm 1 at the defaults on 100 random layouts, against the same plan without the
// acceleration limit: the limit may cost a little, but never collapses the plan to r_min 0
// (issue: a tour that could not fit N slots left only hover, and a max-min objective with a zero
// rate has no gradient). Planned only: the kinematic playback of a plan is the plan.
//
// The unlimited plans take several times as long as the limited ones, so their r_min is read from
// data/alg1_unlimited_r_min.tsv, written by `bench/alg1_layouts.py --layouts 100 --out FILE` at
// the defaults (its third column); regenerate it when the planner or the defaults change.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

std::map<int, double> unlimited_r_min_bits() {
  const char* src = std::getenv("SKYRELAY_SOURCE_DIR");
  std::ifstream in(std::string(src ? src : ".") + "/tests/cosim/data/alg1_unlimited_r_min.tsv");
  std::map<int, double> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream row(line);
    int seed = 0;
    double limited = 0.0, unlimited = 0.0;
    if (row >> seed >> limited >> unlimited) out[seed] = unlimited;
  }
  return out;
}

TEST(Alg1Layouts, AtTheDefaultsTheAccelerationLimitNeverCollapsesThePlan) {
  const std::map<int, double> reference = unlimited_r_min_bits();
  ASSERT_EQ(reference.size(), 100u) << "tests/cosim/data/alg1_unlimited_r_min.tsv";
#if defined(__SANITIZE_ADDRESS__)
  const int layouts = 2;  // the sanitizer build checks memory; the release build runs them all
#else
  const int layouts = 100;
#endif
  double ratio_sum = 0.0, worst = 1e300;
  int worst_seed = 0;
  for (int seed = 1; seed <= layouts; ++seed) {
    // Every key the default (FDR with 12 antennas, K = 10 in 750 m x 750 m, -84 dBm, 45 Wh, the
    // vehicle's own power, a 2 m/s^2 limit) but the layout's seed. (A 15 Wh pack, a third of the
    // flight, does not meet the 85 % here: docs/VALIDATION.md, section 6.)
    const scenarios::Scenario s = scenarios::load_default_scenario(
        {"seed=" + std::to_string(seed), "physics.engine=kinematic", "render.enabled=false"});
    planner::PlannerOptions o = scenarios::planner_options(s);
    o.threads = 0;
    const planner::Plan limited = planner::make_plan(scenarios::planner_problem(s), o);
    const double r = limited.summary.r_min_bits, u = reference.at(seed);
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
