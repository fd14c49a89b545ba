// Costs of the analytic models and of one kinematic run (the foundation's hot paths).

#include <benchmark/benchmark.h>

#include "skyrelay/cosim/run.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/radio/link.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace {

using namespace skyrelay;

void BM_RadioEvaluateFdr(benchmark::State& st) {
  const radio::LinkModel lm = scenarios::link_model(scenarios::load_default_scenario());
  Eigen::Vector3d uav(0, 0, 100);
  for (auto _ : st) {
    uav.x() += 1e-6;
    benchmark::DoNotOptimize(radio::evaluate(lm, {300, 200, 0}, uav, {0, 0, 15}));
  }
}
BENCHMARK(BM_RadioEvaluateFdr);

void BM_RadioEvaluateRis(benchmark::State& st) {
  const radio::LinkModel lm =
      scenarios::link_model(scenarios::load_default_scenario({"payload.type=ris"}));
  Eigen::Vector3d uav(0, 0, 100);
  for (auto _ : st) {
    uav.x() += 1e-6;
    benchmark::DoNotOptimize(radio::evaluate(lm, {300, 200, 0}, uav, {0, 0, 15}));
  }
}
BENCHMARK(BM_RadioEvaluateRis);

// A hover instance as a sweep would run it: plan only (the sweep's unit of work).
void BM_HoverPlan(benchmark::State& st) {
  const scenarios::Scenario s = scenarios::load_default_scenario();
  const planner::Problem pr = scenarios::planner_problem(s);
  const planner::PlannerOptions opt = scenarios::planner_options(s);
  for (auto _ : st) benchmark::DoNotOptimize(planner::make_plan(pr, opt));
}
BENCHMARK(BM_HoverPlan)->Unit(benchmark::kMicrosecond);

// The embedded default end to end (plan + 223 s kinematic flight at 1 kHz + radio each step).
void BM_DefaultRun(benchmark::State& st) {
  const scenarios::Scenario s = scenarios::load_default_scenario();
  for (auto _ : st) benchmark::DoNotOptimize(cosim::run(s));
}
BENCHMARK(BM_DefaultRun)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
