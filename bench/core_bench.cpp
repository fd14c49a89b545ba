// Costs of the analytic models and of one kinematic run (the foundation's hot paths).

#include <benchmark/benchmark.h>

#include "skyrelay/cosim/run.hpp"
#include "skyrelay/physics/rigid_body.hpp"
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

// The co-simulation loop per physics step: Bullet body + controller + motors + radio for the
// served GN + integration of bits and energy + logging at 100 Hz. The embedded default flies
// 223 s at 1 kHz: 223 000 steps; the rate is reported as steps/s.
void BM_CosimFlight(benchmark::State& st, const char* engine) {
  const scenarios::Scenario s =
      scenarios::load_default_scenario({std::string("physics.engine=") + engine});
  const planner::Plan plan =
      planner::make_plan(scenarios::planner_problem(s), scenarios::planner_options(s));
  long steps = 0;
  for (auto _ : st) {
    const cosim::RunRecord r = cosim::fly_plan(s, plan);
    steps += r.steps;
    benchmark::DoNotOptimize(r.flown_r_min_bits);
  }
  st.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  st.counters["ns_per_step"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK_CAPTURE(BM_CosimFlight, bullet, "bullet")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CosimFlight, kinematic, "kinematic")->Unit(benchmark::kMillisecond);

// A bare Bullet step of the same body (FDR A_n = 12 on the 0.5 m frame), hovering thrust.
void BM_BareBulletStep(benchmark::State& st) {
  const double m = 3.25 + 12 * 8e-3;
  physics::RigidBody body(m, {0.076, 0.076, 0.14}, {0.25, 0.25, 0.075}, 9.8, {0, 0, 100});
  const Eigen::Vector3d thrust(0, 0, m * 9.8), torque = Eigen::Vector3d::Zero();
  for (auto _ : st) {
    body.step(1e-3, thrust, torque);
    benchmark::DoNotOptimize(body.p_world_m());
  }
}
BENCHMARK(BM_BareBulletStep);

// The embedded default end to end (plan + 223 s flight at 1 kHz + radio each step).
void BM_DefaultRun(benchmark::State& st) {
  const scenarios::Scenario s = scenarios::load_default_scenario();
  for (auto _ : st) benchmark::DoNotOptimize(cosim::run(s));
}
BENCHMARK(BM_DefaultRun)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
