// Planner timings on the reference instance of the issue (the paper's Fig. 5 setting):
// K = 10 GNs uniform in [-375, 375]^2 (skyrelay::Rng seed 1), L = 750 m, FDR with
// A_n = 12 (A_t = A_r = 6), noise -84 dBm, 45 Wh, AT4130 motors, Table I/II otherwise.
//
//   bench_planner --benchmark_filter=ScaStep      time of one SCA step vs N
//   bench_planner --benchmark_filter=Milp         PA.2 by MILP vs N
//   bench_planner --benchmark_filter=Alg1Fast     Algorithm 1, fast N search
//   bench_planner --benchmark_filter=Alg1Exhaustive
//   bench_planner --benchmark_filter=Alg1Threads  the embedded default scenario with
//                                                 planner.algorithm=alg1, 1 vs T threads
// Counters report r_min in Mbit and the chosen N.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/planner/sca.hpp"
#include "skyrelay/planner/schedule.hpp"
#include "skyrelay/planner/trajectory.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace {

// Results go into the label (the counters of the installed benchmark build print garbage).
std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

double spread_of(const benchmark::State& state, int arg) {
  return static_cast<double>(state.range(arg)) / 100.0;
}

using namespace skyrelay;
using namespace skyrelay::planner;

// spread = 1: the layout; spread < 1 shrinks the same layout towards the BS
// (spread 0.6: GNs in [-225, 225]^2, every GN reachable by the benchmark shapes).
Problem reference_problem(double spread = 1.0) {
  Problem pr;
  Rng rng(1);
  for (int k = 0; k < 10; ++k) {
    const double x = rng.uniform(-375.0, 375.0);
    const double y = rng.uniform(-375.0, 375.0);
    pr.gn_world_m.emplace_back(spread * x, spread * y, 0.0);
  }
  pr.area_side_m = 750.0;
  pr.link.payload = radio::Payload::fdr;
  pr.link.params.noise_power_w = std::pow(10.0, -8.4) * 1e-3;  // -84 dBm
  pr.link.fdr.antennas_rx = 6;
  pr.link.fdr.antennas_tx = 6;
  pr.power.motor = motor_at4130_kv230();
  pr.power.payload_weight_kg = 12 * 8e-3;
  pr.power.payload_fixed_power_w = 12 * 1.5;
  pr.power.relay_power_factor = 1.0 + 1.875;
  pr.power.battery_j = 45.0 * 3600.0;
  return pr;
}

void BM_MilpSchedule(benchmark::State& state) {
  const Problem pr = reference_problem(spread_of(state, 1));
  const int n = static_cast<int>(state.range(0));
  const Plan init = benchmark_plan(pr, Shape::spiral, n, ScheduleKind::benchmark);
  Eigen::MatrixXd rate, relay;
  link_tables(pr, init.position_m, rate, relay);
  ScheduleResult r;
  for (auto _ : state) {
    r = optimal_schedule_milp(rate, 1.0, PlannerOptions{}.milp);
    benchmark::ClobberMemory();
  }
  state.SetLabel(fmt("r_min %.3f Mbit, LP bound %.3f Mbit, gap %.4f", r.r_min_bits / 1e6,
                     r.upper_bound_bits / 1e6, r.gap) +
                 " " + r.status);
}
BENCHMARK(BM_MilpSchedule)->ArgsProduct({{60, 120, 220}, {100, 60}})->Unit(benchmark::kMillisecond);

void BM_ScaStep(benchmark::State& state) {
  const Problem pr = reference_problem(spread_of(state, 1));
  const int n = static_cast<int>(state.range(0));
  const Plan init = benchmark_plan(pr, Shape::spiral, n, ScheduleKind::optimal);
  ScaResult r;
  for (auto _ : state) {
    r = sca_trajectory(pr, init.position_m, init.served_gn, 1, ScaOptions{});
    benchmark::ClobberMemory();
  }
  const double evals = r.trace.empty() ? 0.0 : r.trace.front().evaluations;
  const double step_ms = r.trace.empty() ? 0.0 : 1e3 * r.trace.front().wall_time_s;
  state.SetLabel(fmt("r_min %.3f -> %.3f Mbit, %.0f evaluations, %.3f ms/evaluation",
                     init.summary.r_min_bits / 1e6, r.r_min_bits / 1e6, evals,
                     evals > 0.0 ? step_ms / evals : 0.0));
}
BENCHMARK(BM_ScaStep)
    ->ArgsProduct({{60, 100, 140, 180, 220}, {100, 60}})
    ->Unit(benchmark::kMillisecond);

// A whole SCA (up to 20 steps) from the spiral, GN spread 0.6, for a number of control
// points M (0: automatic): the time per step and what M buys in r_min.
void BM_ScaRun(benchmark::State& state) {
  const Problem pr = reference_problem(0.6);
  const int n = static_cast<int>(state.range(0));
  const Plan init = benchmark_plan(pr, Shape::spiral, n, ScheduleKind::optimal);
  ScaOptions opt;
  opt.control_points = static_cast<int>(state.range(1));
  ScaResult r;
  for (auto _ : state) {
    r = sca_trajectory(pr, init.position_m, init.served_gn, 20, opt);
    benchmark::ClobberMemory();
  }
  double step_s = 0.0;
  for (const ScaStepReport& st : r.trace) step_s += st.wall_time_s;
  state.SetLabel(fmt("r_min %.3f -> %.3f Mbit, %.0f steps, %.1f ms/step",
                     init.summary.r_min_bits / 1e6, r.r_min_bits / 1e6,
                     static_cast<double>(r.trace.size()),
                     1e3 * step_s / std::max<double>(1.0, static_cast<double>(r.trace.size()))) +
                 ", " + r.termination);
}
BENCHMARK(BM_ScaRun)
    ->ArgsProduct({{100, 220}, {0, 16, 32, 48}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

void run_alg1(benchmark::State& state, NSearch search) {
  const Problem pr = reference_problem(spread_of(state, 0));
  PlannerOptions o;
  o.algorithm = Algorithm::alg1;
  o.n_search = search;
  Plan p;
  for (auto _ : state) {
    p = make_plan(pr, o);
    benchmark::ClobberMemory();
  }
  state.SetLabel(fmt("r_min %.3f Mbit, N %.0f, %.0f candidates, %.0f SCA steps",
                     p.summary.r_min_bits / 1e6, p.summary.slots, p.summary.candidates,
                     p.summary.sca_steps) +
                 ", init " + p.summary.init);
}
void BM_Alg1Fast(benchmark::State& state) {
  run_alg1(state, NSearch::fast);
}
void BM_Alg1Exhaustive(benchmark::State& state) {
  run_alg1(state, NSearch::exhaustive);
}
// Arg: GN spread in percent (100: the layout).
BENCHMARK(BM_Alg1Fast)->Arg(100)->Arg(60)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_Alg1Exhaustive)->Arg(100)->Arg(60)->Iterations(1)->Unit(benchmark::kSecond);

// The reference instance (`skyrelay run --set planner.algorithm=alg1`), planned on
// one thread and on T threads in each iteration. The time is that of T threads; the label
// gives both and their ratio (the speed-up), and whether the two plans are identical (they
// must be). Args: 0 fast / 1 exhaustive search, T.
void BM_Alg1Threads(benchmark::State& state) {
  const bool exhaustive = state.range(0) == 1;
  const scenarios::Scenario s = scenarios::load_default_scenario(
      {"planner.algorithm=alg1",
       exhaustive ? "planner.n_search=exhaustive" : "planner.n_search=fast"});
  const Problem pr = scenarios::planner_problem(s);
  PlannerOptions o = scenarios::planner_options(s);
  using Clock = std::chrono::steady_clock;
  auto timed = [&](int threads, Plan& p) {
    o.threads = threads;
    const auto t0 = Clock::now();
    p = make_plan(pr, o);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  Plan one, many;
  double one_s = 0.0, many_s = 0.0;
  for (auto _ : state) {
    one_s = timed(1, one);
    many_s = timed(static_cast<int>(state.range(1)), many);
    state.SetIterationTime(many_s);
  }
  const bool same = one.position_m == many.position_m && one.served_gn == many.served_gn &&
                    one.summary.r_min_bits == many.summary.r_min_bits;
  state.SetLabel(fmt("r_min %.3f Mbit, N %.0f; 1 thread %.2f s, T threads %.2f s",
                     one.summary.r_min_bits / 1e6, one.summary.slots, one_s, many_s) +
                 fmt(", speed-up %.2f", one_s / many_s) + (same ? ", identical" : ", DIFFERENT"));
}
BENCHMARK(BM_Alg1Threads)
    ->ArgsProduct({{0, 1}, {2}})
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);

void run_benchmark_shape(benchmark::State& state, Algorithm a, ScheduleKind s) {
  const Problem pr = reference_problem(spread_of(state, 1));
  PlannerOptions o;
  o.algorithm = a;
  o.schedule = s;
  o.n_search = NSearch::exhaustive;
  Plan p;
  for (auto _ : state) {
    p = make_plan(pr, o);
    benchmark::ClobberMemory();
  }
  state.SetLabel(fmt("r_min %.3f Mbit, N %.0f, size %.1f m", p.summary.r_min_bits / 1e6,
                     p.summary.slots, p.summary.size_m));
}
void BM_ShapeBenchmarkSchedule(benchmark::State& state) {
  run_benchmark_shape(state, static_cast<Algorithm>(state.range(0)), ScheduleKind::benchmark);
}
void BM_ShapeOptimalSchedule(benchmark::State& state) {
  run_benchmark_shape(state, static_cast<Algorithm>(state.range(0)), ScheduleKind::optimal);
}
// Args: 1 circle, 2 rhombus, 3 spiral (Algorithm enum order); GN spread in percent.
BENCHMARK(BM_ShapeBenchmarkSchedule)
    ->ArgsProduct({{1, 2, 3}, {100, 60}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK(BM_ShapeOptimalSchedule)
    ->ArgsProduct({{1, 2, 3}, {100, 60}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
