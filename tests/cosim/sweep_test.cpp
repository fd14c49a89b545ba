// The sweep engine: seeds, determinism across job counts, resume, statistics, failures.

#include "skyrelay/cosim/sweep.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  explicit TempDir(const std::string& tag)
      : path_(fs::temp_directory_path() /
              ("skyrelay_sweep_test_" + tag + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Hover FDR plans take microseconds: 2 x 2 grid x 4 layouts = 16 instances.
const char* kTinySweep = R"(
name: tiny
base: default
scenario:
  planner.algorithm: hover
  radio.noise_power_dbm: -114
monte_carlo: 4
seed: 7
grid:
  uav.battery_wh: [30, 45]
  payload.antennas: {start: 2, stop: 12, step: 10}
record: [gn_bits, layout]
)";

SweepSpec tiny(const fs::path& dir, const std::string& text = kTinySweep) {
  const fs::path file = dir / "tiny.yaml";
  std::ofstream(file) << text;
  return load_sweep_file(file);
}

/// Every dataset under /grid, /instances and /stats (wall times excepted: they are the
/// only thing that legitimately differs between runs), as raw bytes, plus root attributes.
std::map<std::string, std::string> contents(const fs::path& file) {
  H5Reader r(file);
  std::map<std::string, std::string> out;
  for (const std::string group : {"/grid", "/instances", "/stats"}) {
    if (!r.exists(group)) continue;
    for (const auto& name : r.list(group)) {
      const std::string p = group + "/" + name;
      if (name.find("wall_time") != std::string::npos) continue;
      std::string bytes;
      if (name == "seed") {
        const auto v = r.read_uint64(p);
        bytes.assign(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
      } else {
        try {
          const auto v = r.read_double(p);
          bytes.assign(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
        } catch (const H5Error&) {
          for (const auto& s : r.read_strings(p)) bytes += s + '\0';
        }
      }
      out[p] = bytes;
    }
  }
  for (const char* a : {"done", "complete", "instances", "grid_points", "monte_carlo"}) {
    out[std::string("@") + a] = std::to_string(r.attr_int("/", a));
  }
  out["@sweep_hash"] = r.attr_string("/", "sweep_hash");
  return out;
}

SweepOptions quiet(int jobs) {
  SweepOptions o;
  o.jobs = jobs;
  return o;
}

TEST(SweepSpec, ParsesGridRangesAndCases) {
  TempDir dir("parse");
  const SweepSpec s = tiny(dir.path(), R"(
monte_carlo: 4
grid:
  uav.battery_wh: [30, 45]
  payload.antennas: {start: 2, stop: 12, step: 10}
  method:
    - {label: a, planner.schedule: benchmark}
    - {planner.schedule: optimal}
)");
  ASSERT_EQ(s.axes.size(), 3u);
  EXPECT_EQ(s.axes[0].labels, (std::vector<std::string>{"30", "45"}));
  EXPECT_EQ(s.axes[1].labels, (std::vector<std::string>{"2", "12"}));
  EXPECT_EQ(s.axes[1].numeric, (std::vector<double>{2.0, 12.0}));
  EXPECT_TRUE(s.axes[2].is_case);
  EXPECT_EQ(s.axes[2].labels, (std::vector<std::string>{"a", "planner.schedule=optimal"}));
  EXPECT_EQ(s.grid_points(), 8u);
  EXPECT_EQ(s.instances(), 32u);
  // Row-major, first axis slowest.
  EXPECT_EQ(s.unravel(5), (std::vector<std::size_t>{1, 0, 1}));
  EXPECT_EQ(s.grid_overrides(5),
            (std::vector<std::string>{"uav.battery_wh=45", "payload.antennas=2",
                                      "planner.schedule=optimal"}));
}

TEST(SweepSpec, RangeValuesAreExactText) {
  TempDir dir("range");
  const SweepSpec s = tiny(dir.path(), R"(
grid:
  payload.elements: {start: 600, stop: 1600, step: 50}
  radio.snr_threshold_db: {start: 0, stop: 0.3, step: 0.1}
)");
  ASSERT_EQ(s.axes[0].labels.size(), 21u);
  EXPECT_EQ(s.axes[0].labels.front(), "600");
  EXPECT_EQ(s.axes[0].labels.back(), "1600");
  EXPECT_EQ(s.axes[1].labels, (std::vector<std::string>{"0", "0.1", "0.2", "0.3"}));
}

TEST(SweepSpec, ErrorsNameFileAndLine) {
  TempDir dir("errors");
  try {
    (void)tiny(dir.path(), "monte_carlo: 3\ngird:\n  uav.battery_wh: [1]\n");
    FAIL() << "expected SweepError";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("tiny.yaml:2: unknown sweep key 'gird'"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)tiny(dir.path(), "scenario: {uav.mas_kg: 3}\n"), SweepError);
  EXPECT_THROW((void)tiny(dir.path(), "grid: {payload.elements: {start: 1, stop: 0, step: 1}}\n"),
               SweepError);
}

TEST(Sweep, InstanceSeedIsDerivedFromMonteCarloIndexOnly) {
  TempDir dir("seed");
  const SweepSpec s = tiny(dir.path());
  for (int m = 0; m < s.monte_carlo; ++m) {
    EXPECT_EQ(instance_seed(s, m), derive_seed(7, static_cast<std::uint64_t>(m)));
    // Common random numbers: the same layout at every grid point for one m.
    const scenarios::Scenario a = instance_scenario(s, 0, m);
    for (std::size_t g = 1; g < s.grid_points(); ++g) {
      const scenarios::Scenario b = instance_scenario(s, g, m);
      EXPECT_EQ(b.seed, instance_seed(s, m));
      ASSERT_EQ(a.ground_nodes.positions_m.size(), b.ground_nodes.positions_m.size());
      for (std::size_t k = 0; k < a.ground_nodes.positions_m.size(); ++k) {
        EXPECT_EQ(a.ground_nodes.positions_m[k], b.ground_nodes.positions_m[k]);
      }
    }
  }
  // And it is exactly what `skyrelay run` makes of the same --set list.
  const scenarios::Scenario direct = scenarios::load_default_scenario(
      {"planner.algorithm=hover", "radio.noise_power_dbm=-114", "uav.battery_wh=45",
       "payload.antennas=12", "seed=" + std::to_string(derive_seed(7, 3))});
  EXPECT_EQ(scenarios::to_yaml(instance_scenario(s, 3, 3)), scenarios::to_yaml(direct));
  EXPECT_NE(instance_seed(s, 0), instance_seed(s, 1));
}

TEST(Sweep, ResultsDoNotDependOnJobCount) {
  TempDir dir("jobs");
  const SweepSpec s = tiny(dir.path());
  const SweepOutcome one = run_sweep(s, dir.path() / "j1", quiet(1));
  const SweepOutcome two = run_sweep(s, dir.path() / "j2", quiet(2));
  ASSERT_TRUE(one.complete);
  ASSERT_TRUE(two.complete);
  EXPECT_EQ(one.run, 16u);
  EXPECT_EQ(one.failed, 0u);
  const auto a = contents(one.h5_path);
  const auto b = contents(two.h5_path);
  EXPECT_EQ(a.size(), b.size());
  for (const auto& [k, v] : a) {
    ASSERT_TRUE(b.count(k)) << k;
    EXPECT_TRUE(v == b.at(k)) << "differs: " << k;
  }
  H5Reader r(one.h5_path);
  EXPECT_EQ(r.dims("/stats/r_min_bits_mean"), (std::vector<std::uint64_t>{2, 2}));
  EXPECT_EQ(r.dims("/instances/gn_position_m"), (std::vector<std::uint64_t>{16, 10, 2}));
  const auto seeds = r.read_uint64("/instances/seed");
  for (std::size_t i = 0; i < seeds.size(); ++i) EXPECT_EQ(seeds[i], derive_seed(7, i % 4));
}

TEST(Sweep, ResumesAfterAStopAndMatchesAnUninterruptedRun) {
  TempDir dir("resume");
  const SweepSpec s = tiny(dir.path());
  const SweepOutcome full = run_sweep(s, dir.path() / "full", quiet(2));

  const fs::path out = dir.path() / "part";
  SweepOptions stop_after = quiet(2);
  stop_after.max_new_instances = 5;
  const SweepOutcome first = run_sweep(s, out, stop_after);
  EXPECT_FALSE(first.complete);
  EXPECT_EQ(first.run, 5u);
  {
    H5Reader partial(first.h5_path);  // a valid file with what is done
    EXPECT_EQ(partial.attr_int("/", "done"), 5);
    EXPECT_EQ(partial.attr_int("/", "complete"), 0);
  }
  // A SIGKILL mid-write leaves a torn last line: it must be dropped, not misread.
  std::ofstream(first.journal_path, std::ios::app) << "3 1 123 0 4.5e";

  std::atomic<bool> cancel{true};  // Ctrl-C before anything starts: nothing runs
  SweepOptions cancelled = quiet(2);
  cancelled.cancel = &cancel;
  const SweepOutcome none = run_sweep(s, out, cancelled);
  EXPECT_EQ(none.resumed, 5u);
  EXPECT_EQ(none.run, 0u);
  EXPECT_FALSE(none.complete);

  const SweepOutcome rest = run_sweep(s, out, quiet(2));
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.resumed, 5u);
  EXPECT_EQ(rest.run, 11u);
  EXPECT_EQ(contents(rest.h5_path), contents(full.h5_path));

  // A finished sweep reruns as a no-op; a larger --mc only runs the new layouts.
  EXPECT_EQ(run_sweep(s, out, quiet(2)).run, 0u);
  SweepSpec more = s;
  more.monte_carlo = 6;
  const SweepOutcome grown = run_sweep(more, out, quiet(2));
  EXPECT_EQ(grown.resumed, 16u);
  EXPECT_EQ(grown.run, 8u);
}

TEST(Sweep, JournalOfAnotherSweepIsAnErrorNamingTheFile) {
  TempDir dir("hash");
  const SweepSpec s = tiny(dir.path());
  (void)run_sweep(s, dir.path() / "out", quiet(1));
  SweepSpec other = s;
  other.seed = 8;
  try {
    (void)run_sweep(other, dir.path() / "out", quiet(1));
    FAIL() << "expected SweepError";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find((dir.path() / "out" / "journal.txt").string()),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("different sweep"), std::string::npos) << e.what();
  }
}

TEST(SweepStats, SampleStatsAndTQuantile) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706204736, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.776445105, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228138852, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), 1.959963985, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.025, 4), -2.776445105, 1e-8);
  const std::vector<double> v{1, 2, 3, 4, 5};
  const SampleStats s = sample_stats(v);
  EXPECT_EQ(s.n, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(2.5));
  EXPECT_NEAR(s.ci_low, 3.0 - 2.776445105 * std::sqrt(2.5) / std::sqrt(5.0), 1e-9);
  EXPECT_NEAR(s.ci_high, 3.0 + 2.776445105 * std::sqrt(2.5) / std::sqrt(5.0), 1e-9);
  const SampleStats one = sample_stats(std::vector<double>{4.0});
  EXPECT_EQ(one.mean, 4.0);
  EXPECT_EQ(one.std, 0.0);
  EXPECT_TRUE(std::isnan(one.ci_low));
}

TEST(SweepStats, GridPointStatisticsMatchHandComputation) {
  TempDir dir("stats");
  // RIS at -84 dBm is in outage for almost every layout (the paper's closing remark);
  // -114 dBm serves all: both ends of the outage fraction in one sweep.
  const SweepSpec s = tiny(dir.path(), R"(
base: default
scenario: {payload.type: ris, payload.elements: 1400, planner.algorithm: hover}
monte_carlo: 5
seed: 3
grid:
  radio.noise_power_dbm: [-114, -84, -99]
)");
  const SweepOutcome o = run_sweep(s, dir.path() / "out", quiet(2));
  ASSERT_TRUE(o.complete);
  H5Reader r(o.h5_path);
  const auto rmin = r.read_double("/instances/r_min_bits");
  const auto status = r.read_int("/instances/status");
  const auto mean = r.read_double("/stats/r_min_bits_mean");
  const auto sd = r.read_double("/stats/r_min_bits_std");
  const auto lo = r.read_double("/stats/r_min_bits_ci_low");
  const auto hi = r.read_double("/stats/r_min_bits_ci_high");
  const auto outage = r.read_double("/stats/outage_fraction");
  EXPECT_EQ(r.read_double("/grid/radio.noise_power_dbm"), (std::vector<double>{-114, -84, -99}));
  for (std::size_t g = 0; g < 3; ++g) {
    double sum = 0.0, zeros = 0.0;
    for (std::size_t m = 0; m < 5; ++m) {
      ASSERT_EQ(status[g * 5 + m], 0);
      sum += rmin[g * 5 + m];
      zeros += rmin[g * 5 + m] == 0.0;
    }
    const double mu = sum / 5.0;
    double ss = 0.0;
    for (std::size_t m = 0; m < 5; ++m) ss += std::pow(rmin[g * 5 + m] - mu, 2);
    const double sigma = std::sqrt(ss / 4.0);
    const double half = 2.776445105 * sigma / std::sqrt(5.0);
    EXPECT_NEAR(mean[g], mu, 1e-9 * std::max(1.0, mu));
    EXPECT_NEAR(sd[g], sigma, 1e-9 * std::max(1.0, sigma));
    EXPECT_NEAR(lo[g], mu - half, 1e-6 * std::max(1.0, mu));
    EXPECT_NEAR(hi[g], mu + half, 1e-6 * std::max(1.0, mu));
    EXPECT_DOUBLE_EQ(outage[g], zeros / 5.0);
  }
  EXPECT_EQ(outage[0], 0.0);  // -114 dBm: everyone served
  EXPECT_GT(outage[1], 0.5);  // -84 dBm: RIS mostly in outage
}

TEST(Sweep, FailingInstanceIsRecordedWithItsReasonAndTheSweepGoesOn) {
  TempDir dir("fail");
  const SweepSpec s = tiny(dir.path(), R"(
scenario: {planner.algorithm: hover, radio.noise_power_dbm: -114}
monte_carlo: 3
grid:
  uav.battery_wh: [0.001, 45]
  payload.antennas: [12, 1000]
)");
  const SweepOutcome o = run_sweep(s, dir.path() / "out", quiet(2));
  EXPECT_TRUE(o.complete);
  EXPECT_EQ(o.failed, 9u);  // 3 x (0.001 Wh) + 3 x (1000 antennas) + 3 x both
  H5Reader r(o.h5_path);
  const auto status = r.read_int("/instances/status");
  const auto reason = r.read_strings("/instances/reason");
  // Grid point 0: 0.001 Wh, 12 antennas -> PlanError.
  EXPECT_EQ(status[0], static_cast<int>(InstanceStatus::plan_error));
  EXPECT_NE(reason[0].find("cannot power one slot"), std::string::npos) << reason[0];
  // Grid point 1: 1000 antennas is not a valid scenario.
  EXPECT_EQ(status[3], static_cast<int>(InstanceStatus::scenario_error));
  EXPECT_NE(reason[3].find("payload.antennas"), std::string::npos) << reason[3];
  // Grid point 2: 45 Wh, 12 antennas plans.
  for (std::size_t i = 6; i < 9; ++i) {
    EXPECT_EQ(status[i], 0);
    EXPECT_EQ(reason[i], "");
  }
  // A plan error delivers nothing: it counts as r_min = 0; an invalid scenario has no value.
  EXPECT_EQ(r.read_int("/stats/n_infeasible"), (std::vector<std::int32_t>{3, 0, 0, 0}));
  EXPECT_EQ(r.read_int("/stats/n_failed"), (std::vector<std::int32_t>{0, 3, 0, 3}));
  EXPECT_EQ(r.read_int("/stats/n_ok"), (std::vector<std::int32_t>{0, 0, 3, 0}));
  EXPECT_EQ(r.read_double("/stats/outage_fraction"), (std::vector<double>{1, 1, 0, 1}));
  const auto mean = r.read_double("/stats/r_min_bits_mean");
  EXPECT_EQ(mean[0], 0.0);
  EXPECT_TRUE(std::isnan(mean[1]));
  EXPECT_GT(mean[2], 0.0);
}

}  // namespace
}  // namespace skyrelay::cosim
