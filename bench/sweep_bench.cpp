// Sweep throughput: the cost of one instance per sweep kind, and whole small sweeps
// (worker pool + journal + sweep.h5) in instances per second.
//
//   build/bench/bench_sweep [--benchmark_filter=...]
// Run from the repository root (reads scenarios/paper/*.yaml) or set SKYRELAY_SOURCE_DIR.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>

#include "skyrelay/cosim/sweep.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/model.hpp"

namespace {

namespace fs = std::filesystem;
namespace cosim = skyrelay::cosim;

fs::path paper_file(const std::string& name) {
  const char* root = std::getenv("SKYRELAY_SOURCE_DIR");
  return fs::path(root != nullptr ? root : ".") / "scenarios" / "paper" / name;
}

const cosim::SweepSpec& spec(const std::string& name) {
  static std::map<std::string, cosim::SweepSpec> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, cosim::load_sweep_file(paper_file(name))).first;
  return it->second;
}

/// One instance (scenario resolution + planning), cycling over grid points and layouts.
void instance(benchmark::State& state, const std::string& file) {
  const cosim::SweepSpec& s = spec(file);
  std::size_t i = 0;
  for (auto _ : state) {
    const cosim::InstanceResult r =
        cosim::run_instance(s, (i / static_cast<std::size_t>(s.monte_carlo)) % s.grid_points(),
                            static_cast<int>(i % static_cast<std::size_t>(s.monte_carlo)));
    benchmark::DoNotOptimize(r.r_min_bits);
    i += 7919;  // a prime stride visits grid points and layouts evenly
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_InstanceFig3Ris(benchmark::State& state) {
  instance(state, "fig3_ris_elements.yaml");
}
void BM_InstanceFig4Fdr(benchmark::State& state) {
  instance(state, "fig4_fdr_antennas.yaml");
}
void BM_InstanceFig5Alg1(benchmark::State& state) {
  instance(state, "fig5_fdr_trajectories.yaml");
}
BENCHMARK(BM_InstanceFig3Ris)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InstanceFig4Fdr)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InstanceFig5Alg1)->Unit(benchmark::kMillisecond)->Iterations(12);

/// The parts of a hover instance: resolving the scenario, then planning it.
void BM_ScenarioResolution(benchmark::State& state) {
  const cosim::SweepSpec& s = spec("fig3_ris_elements.yaml");
  int m = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cosim::instance_scenario(s, 17, m++ % s.monte_carlo));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScenarioResolution)->Unit(benchmark::kMicrosecond);

void BM_HoverPlanRis(benchmark::State& state) {
  const auto sc = cosim::instance_scenario(spec("fig3_ris_elements.yaml"), 17, 0);
  const auto problem = skyrelay::scenarios::planner_problem(sc);
  const auto options = skyrelay::scenarios::planner_options(sc);
  for (auto _ : state) benchmark::DoNotOptimize(skyrelay::planner::make_plan(problem, options));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HoverPlanRis)->Unit(benchmark::kMicrosecond);

/// A whole sweep (pool, journal, sweep.h5) at range(0) Monte Carlo layouts on
/// range(1) threads; items/s is instances per second end to end.
void sweep(benchmark::State& state, const std::string& file) {
  cosim::SweepSpec s = spec(file);
  s.monte_carlo = static_cast<int>(state.range(0));
  cosim::SweepOptions opt;
  opt.jobs = static_cast<int>(state.range(1));
  const fs::path dir =
      fs::temp_directory_path() / ("skyrelay_bench_sweep_" + std::to_string(::getpid()));
  for (auto _ : state) {
    fs::remove_all(dir);  // from scratch each time: no resume
    benchmark::DoNotOptimize(cosim::run_sweep(s, dir, opt));
  }
  fs::remove_all(dir);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.instances()));
}
void BM_SweepFig3(benchmark::State& state) {
  sweep(state, "fig3_ris_elements.yaml");
}
void BM_SweepFig4(benchmark::State& state) {
  sweep(state, "fig4_fdr_antennas.yaml");
}
BENCHMARK(BM_SweepFig3)->Args({20, 1})->Args({20, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SweepFig4)->Args({20, 1})->Args({20, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
