// The sweep engine: seeds, determinism across job counts, resume, statistics, failures.

#include "skyrelay/cosim/sweep.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/sweep_slurm.hpp"
#include "skyrelay/scenarios/scenario.hpp"
#include "../common/temp_dir.hpp"
#include "sweep_contents.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
using testing::contents;

using skyrelay::testing::TempDir;  // each test's folder, removed at its end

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

/// The message of the SweepError that loading `text` as tiny.yaml throws ("" if none).
std::string load_error(const fs::path& dir, const std::string& text) {
  try {
    (void)tiny(dir, text);
  } catch (const SweepError& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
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
    EXPECT_NE(std::string(e.what()).find((dir.path() / "out").string()), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("another sweep"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------
// The whole sweep file is validated before anything runs.

TEST(SweepSpec, GridKeyTypoIsRefusedUpFrontWithFileLineAndDidYouMean) {
  TempDir dir("typo");
  const std::string e =
      load_error(dir.path(), "monte_carlo: 2\ngrid:\n  payload.antenas: [2, 4]\n");
  EXPECT_TRUE(has(e, "tiny.yaml:3: grid: payload.antenas: unknown key")) << e;
  EXPECT_TRUE(has(e, "did you mean `payload.antennas`")) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 0) << "one line per problem, once: " << e;
}

TEST(SweepSpec, BadGridValueAndBadCaseAreNamedAtTheirLines) {
  TempDir dir("values");
  const std::string e = load_error(dir.path(), R"(grid:
  payload.antennas: [2,
    four]
  method:
    - {label: a, planner.algorithm: circel}
)");
  EXPECT_TRUE(has(e, "tiny.yaml:3: grid: payload.antennas: expected an integer")) << e;
  EXPECT_TRUE(has(e, "got four")) << e;
  EXPECT_TRUE(has(e, "tiny.yaml:5: grid.method[0] (a): planner.algorithm:")) << e;
  EXPECT_TRUE(has(e, "did you mean `circle`")) << e;
}

TEST(SweepSpec, RangeCountIsCheckedBeforeAnyValueIsMade) {
  TempDir dir("count");
  const std::string tiny_step =
      load_error(dir.path(), "grid:\n  payload.elements: {start: 600, stop: 1600, step: 1e-300}\n");
  EXPECT_TRUE(has(tiny_step, "tiny.yaml:2: grid.payload.elements:")) << tiny_step;
  EXPECT_TRUE(has(tiny_step, "1e+303 values (at most 1000000)")) << tiny_step;
  const std::string away =
      load_error(dir.path(), "grid:\n  payload.elements: {start: 600, stop: 1600, step: -50}\n");
  EXPECT_TRUE(has(away, "leads away from stop")) << away;
  const std::string inf =
      load_error(dir.path(), "grid:\n  payload.elements: {start: 600, stop: .inf, step: 50}\n");
  EXPECT_TRUE(has(inf, "stop: expected a finite number")) << inf;
  const std::string total = load_error(
      dir.path(),
      "monte_carlo: 1000000\ngrid:\n  payload.elements: {start: 1, stop: 100, step: 1}\n");
  EXPECT_TRUE(has(total, "more than the 10000000 instances")) << total;
}

TEST(SweepSpec, DuplicateKeysAreRefusedWithBothLines) {
  TempDir dir("dup");
  const std::string grid =
      load_error(dir.path(), "grid:\n  payload.antennas: [2, 4]\n  payload.antennas: [6]\n");
  EXPECT_TRUE(has(grid, "tiny.yaml:3: grid.payload.antennas: duplicate key (first at line 2)"))
      << grid;
  const std::string top = load_error(dir.path(), "seed: 1\nmonte_carlo: 2\nseed: 2\n");
  EXPECT_TRUE(has(top, "tiny.yaml:3: seed: duplicate key (first at line 1)")) << top;
  const std::string scenario =
      load_error(dir.path(), "scenario:\n  uav.mass_kg: 3\n  uav.mass_kg: 4\n");
  EXPECT_TRUE(has(scenario, "tiny.yaml:3: scenario.uav.mass_kg: duplicate key")) << scenario;
  const std::string value = load_error(dir.path(), "grid:\n  payload.antennas: [2, 4, 2]\n");
  EXPECT_TRUE(has(value, "duplicate value '2' (first at line 2)")) << value;
  const std::string two_axes = load_error(dir.path(), R"(grid:
  planner.algorithm: [hover, circle]
  method:
    - {label: a, planner.algorithm: spiral}
)");
  EXPECT_TRUE(has(two_axes, "grid.method: sets planner.algorithm, which grid.planner.algorithm"))
      << two_axes;
}

TEST(SweepSpec, TopLevelValuesNameTheKeyAndTheExpectedType) {
  TempDir dir("types");
  const std::string e = load_error(dir.path(), "monte_carlo: many\nseed: abc\nfly: maybe\n");
  EXPECT_TRUE(has(e, "tiny.yaml:1: monte_carlo: expected an integer in [1, 1000000], got many"))
      << e;
  EXPECT_TRUE(
      has(e, "tiny.yaml:2: seed: expected an integer in [0, 18446744073709551615], got abc"))
      << e;
  EXPECT_TRUE(has(e, "tiny.yaml:3: fly: expected true or false, got maybe")) << e;
  EXPECT_TRUE(has(load_error(dir.path(), "monte_carlo: 0\n"), "got 0"));
  const std::string base = load_error(dir.path(), "base: no_such_base.yaml\n");
  EXPECT_TRUE(has(base, "tiny.yaml:1: base:")) << base;
  EXPECT_TRUE(has(base, "no_such_base.yaml")) << base;
}

TEST(SweepSpec, GridPointsAreValidatedAsWholeScenarios) {
  TempDir dir("joint");
  // Each value is valid on its own (12 kg on the default AT4130, the MN505-S at the default
  // mass); together the MN505-S cannot hover 12 kg with the required thrust margin.
  const std::string e = load_error(dir.path(), R"(scenario: {payload.type: fdr}
grid:
  uav.mass_kg: [3, 12]
  uav.vehicle: [at4130, mn505s]
)");
  EXPECT_TRUE(has(e, "tiny.yaml: grid point 3 (uav.mass_kg=12; uav.vehicle=mn505s)")) << e;
  EXPECT_FALSE(has(e, "grid point 0")) << e;
}

TEST(SweepSpec, ScenarioOverrideErrorsPointAtTheirLine) {
  TempDir dir("scenario");
  const std::string e = load_error(dir.path(), "seed: 1\nscenario:\n  uav.mas_kg: 3\n");
  EXPECT_TRUE(has(e, "tiny.yaml:3: scenario: uav.mas_kg: unknown key")) << e;
  std::ofstream(dir.path() / "ok.yaml") << kTinySweep;
  try {
    (void)load_sweep_file(dir.path() / "ok.yaml", {"uav.mass_kg=-1"});
    FAIL() << "expected SweepError";
  } catch (const SweepError& err) {
    EXPECT_TRUE(has(err.what(), "--set: uav.mass_kg:")) << err.what();
  }
}

TEST(SweepSpec, MonteCarloOverPinnedPositionsWarns) {
  TempDir dir("pinned");
  const SweepSpec pinned = tiny(dir.path(), R"(monte_carlo: 5
scenario:
  ground_nodes.positions_m: [[10, 20], [300, 40]]
grid:
  payload.antennas: [2, 4]
)");
  ASSERT_EQ(sweep_warnings(pinned).size(), 1u);
  EXPECT_TRUE(has(sweep_warnings(pinned)[0], "pinned GN positions")) << sweep_warnings(pinned)[0];
  SweepSpec one = pinned;
  one.monte_carlo = 1;
  EXPECT_TRUE(sweep_warnings(one).empty());
  EXPECT_TRUE(sweep_warnings(tiny(dir.path())).empty()) << "random layouts: no warning";
}

TEST(SweepSpec, MonteCarloOverrideIsBounded) {
  TempDir dir("mc");
  SweepSpec s = tiny(dir.path());
  EXPECT_THROW(set_monte_carlo(s, 0), SweepError);
  EXPECT_THROW(set_monte_carlo(s, -3), SweepError);
  EXPECT_THROW(set_monte_carlo(s, 5'000'000), SweepError);
  try {
    set_monte_carlo(s, 0);
  } catch (const SweepError& e) {
    EXPECT_LT(std::string(e.what()).size(), 80u) << "a short message: " << e.what();
  }
  set_monte_carlo(s, 9);
  EXPECT_EQ(s.instances(), 36u);
}

// ---------------------------------------------------------------------------------------
// Shards, merge, status.

TEST(SweepShard, ShardsPartitionTheInstancesInterleaved) {
  TempDir dir("shards");
  const SweepSpec s = tiny(dir.path());  // 16 instances
  const auto order = run_order(s);
  std::multiset<std::size_t> all;
  for (int k = 0; k < 3; ++k) {
    const auto share = shard_instances(s, {k, 3});
    EXPECT_GE(share.size(), 5u);
    EXPECT_LE(share.size(), 6u);
    all.insert(share.begin(), share.end());
    // Interleaved: the share takes every third entry of the run order.
    for (std::size_t j = 0; j < share.size(); ++j) EXPECT_EQ(share[j], order[3 * j + k]);
    for (const std::size_t i : share) EXPECT_EQ(shard_of(s, i, 3), k) << i;
  }
  EXPECT_EQ(all.size(), 16u);
  EXPECT_EQ(std::set<std::size_t>(all.begin(), all.end()).size(), 16u) << "disjoint";
  EXPECT_EQ(parse_shard("3/4"), (Shard{3, 4}));
  for (const char* bad : {"4/4", "-1/4", "1/0", "1", "a/b", "1/4x", ""}) {
    EXPECT_THROW((void)parse_shard(bad), SweepError) << bad;
  }
}

TEST(SweepShard, MergedShardsEqualTheOneMachineSweep) {
  TempDir dir("merge");
  const SweepSpec s = tiny(dir.path());
  const SweepOutcome whole = run_sweep(s, dir.path() / "one", quiet(2));
  const fs::path out = dir.path() / "sharded";
  for (int k = 0; k < 3; ++k) {
    SweepOptions o = quiet(1);
    o.shard = {k, 3};
    const SweepOutcome r = run_sweep(s, out, o);
    EXPECT_TRUE(r.complete);
    EXPECT_TRUE(r.h5_path.empty()) << "a shard writes no sweep.h5";
    EXPECT_EQ(r.journal_path, SweepDir{out}.journal({k, 3}));
  }
  EXPECT_FALSE(fs::exists(out / "sweep.h5"));
  const MergeOutcome m = merge_sweep(out);
  EXPECT_TRUE(m.complete);
  EXPECT_EQ(m.journals, 3u);
  EXPECT_EQ(contents(m.h5_path), contents(whole.h5_path));
  // The one-machine command over the shards' folder runs nothing and writes the same file.
  const SweepOutcome again = run_sweep(s, out, quiet(2));
  EXPECT_EQ(again.run, 0u);
  EXPECT_EQ(again.resumed, 16u);
  EXPECT_EQ(contents(again.h5_path), contents(whole.h5_path));
}

TEST(SweepShard, MergeOfIncompleteShardsNamesTheMissingInstances) {
  TempDir dir("partial");
  const SweepSpec s = tiny(dir.path());
  const fs::path out = dir.path() / "out";
  for (int k : {0, 2}) {
    SweepOptions o = quiet(1);
    o.shard = {k, 4};
    (void)run_sweep(s, out, o);
  }
  const MergeOutcome m = merge_sweep(out);
  EXPECT_FALSE(m.complete);
  const auto expected = shard_instances(s, {1, 4});
  std::vector<std::size_t> missing = shard_instances(s, {3, 4});
  missing.insert(missing.end(), expected.begin(), expected.end());
  std::sort(missing.begin(), missing.end());
  EXPECT_EQ(m.missing, missing);
  const std::string text = describe_missing(s, m.missing, 4);
  EXPECT_TRUE(has(text, "shard 1/4: 4, shard 3/4: 4")) << text;
  H5Reader r(m.h5_path);
  EXPECT_EQ(r.attr_int("/", "complete"), 0);
  EXPECT_EQ(r.attr_int("/", "done"), 8);

  const SweepStatus st = sweep_status(out);
  EXPECT_EQ(st.shard_count, 4);
  EXPECT_EQ(st.done, 8u);
  ASSERT_EQ(st.shards.size(), 4u);
  EXPECT_EQ(st.shards[0].done, st.shards[0].total);
  EXPECT_EQ(st.shards[1].done, 0u);
  EXPECT_FALSE(st.shards[1].started);
  EXPECT_FALSE(st.h5_complete);
  EXPECT_GT(st.remaining_core_s, 0.0);
}

TEST(SweepShard, AShardSkipsWhatAnotherLayoutOfShardsFinished) {
  TempDir dir("relayout");
  const SweepSpec s = tiny(dir.path());
  const fs::path out = dir.path() / "out";
  SweepOptions half = quiet(1);
  half.shard = {0, 2};
  const SweepOutcome first = run_sweep(s, out, half);
  SweepOptions quarter = quiet(1);
  quarter.shard = {0, 4};  // its share lies inside shard 0/2's
  const SweepOutcome second = run_sweep(s, out, quarter);
  EXPECT_EQ(second.run, 0u);
  EXPECT_EQ(second.resumed, second.total);
  EXPECT_EQ(first.run, 8u);
}

TEST(SweepShard, FolderOfAnotherSweepAndPlantedLinksAreRefused) {
  TempDir dir("links");
  const SweepSpec s = tiny(dir.path());
  const fs::path out = dir.path() / "out";
  fs::create_directories(out);
  const fs::path target = dir.path() / "elsewhere.txt";
  std::ofstream(target) << "precious\n";
  fs::create_symlink(target, out / "journal.txt");
  EXPECT_THROW((void)run_sweep(s, out, quiet(1)), SweepError);
  std::ifstream in(target);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "precious") << "the link's target was written through";
  EXPECT_THROW((void)merge_sweep(dir.path() / "not_a_sweep"), SweepError);
}

TEST(SweepSlurm, ArrayListsAndDryRunScripts) {
  EXPECT_EQ(slurm_array_list({0, 1, 2, 3}), "0-3");
  EXPECT_EQ(slurm_array_list({1, 3, 4, 5, 9}), "1,3-5,9");
  EXPECT_EQ(slurm_array_list({7}), "7");
  TempDir dir("slurm");
  const SweepSpec s = tiny(dir.path());
  SlurmOptions o;
  o.tasks = 3;
  o.cpus_per_task = 2;
  o.time = "01:30:00";
  o.dry_run = true;
  o.skyrelay_exe = "/opt/skyrelay/bin/skyrelay";
  o.sweep_file = "sweeps/tiny.yaml";
  o.working_dir = dir.path();
  const SlurmSubmission sub = submit_slurm(s, dir.path() / "out", o);
  EXPECT_EQ(sub.tasks, 3);
  EXPECT_EQ(sub.submitted, (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(sub.array_job_id.empty());
  std::ifstream in(sub.sweep_script);
  const std::string script((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* part :
       {"#SBATCH --array=0-2", "#SBATCH --cpus-per-task=2", "#SBATCH --time=01:30:00",
        "'/opt/skyrelay/bin/skyrelay' sweep "
        "'sweeps/tiny.yaml'",
        "--shard \"${SLURM_ARRAY_TASK_ID}/3\"", "--jobs \"${SLURM_CPUS_PER_TASK:-1}\"", "--mc 4"}) {
    EXPECT_TRUE(has(script, part)) << part << "\n" << script;
  }
  EXPECT_TRUE(fs::exists(sub.merge_script));
  // More tasks than instances are capped; bad options are refused before anything.
  o.tasks = 50;
  EXPECT_EQ(submit_slurm(s, dir.path() / "out", o).tasks, 16);
  for (const char* good : {"04:00:00", "1-04:00:00", "120-00:30:00"}) {
    o.time = good;
    EXPECT_NO_THROW((void)submit_slurm(s, dir.path() / "out", o)) << good;
  }
  for (const char* bad : {"90 minutes", "4:0:00", "04:00", "-04:00:00", "1-04:00:00x"}) {
    o.time = bad;
    EXPECT_THROW((void)submit_slurm(s, dir.path() / "out2", o), SweepError) << bad;
  }
  o.time.clear();
  o.partition = "gpu; rm -rf /";
  EXPECT_THROW((void)submit_slurm(s, dir.path() / "out2", o), SweepError);
  EXPECT_FALSE(fs::exists(dir.path() / "out2"));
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

TEST(SweepStats, AggregationIsPureAndFollowsTheStatisticsRules) {
  TempDir dir("aggregate");
  // 2 grid points x 4 layouts of made-up results: no planning, no file.
  const SweepSpec s = tiny(dir.path(), "monte_carlo: 4\ngrid:\n  payload.antennas: [2, 12]\n");
  std::vector<InstanceResult> results(8);
  std::vector<char> done(8, 1);
  const double bits[8] = {4e6, 0.0, 2e6, 6e6, 1e6, 1e6, 1e6, 1e6};
  for (std::size_t i = 0; i < 8; ++i) {
    results[i].grid_index = static_cast<std::int32_t>(i / 4);
    results[i].mc_index = static_cast<std::int32_t>(i % 4);
    results[i].r_min_bits = bits[i];
    results[i].slots = 10;
    results[i].energy_j = 100.0 * static_cast<double>(i);
  }
  results[2].status = InstanceStatus::plan_error;  // counts as 0 delivered
  results[3].status = InstanceStatus::failed;      // left out of r_min
  done[7] = 0;                                     // not finished
  const SweepAggregate a = aggregate_sweep(s, results, done);
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_EQ(a.n_done, 7u);
  const GridPointStats& p0 = a.points[0];
  EXPECT_EQ(p0.n_done, 4u);
  EXPECT_EQ(p0.n_ok, 2u);
  EXPECT_EQ(p0.n_infeasible, 1u);
  EXPECT_EQ(p0.n_failed, 1u);
  EXPECT_DOUBLE_EQ(p0.r_min_bits.mean, (4e6 + 0.0 + 0.0) / 3.0);  // ok + infeasible as 0
  EXPECT_DOUBLE_EQ(p0.outage_fraction, 3.0 / 4.0);                // zero, infeasible, failed
  EXPECT_DOUBLE_EQ(p0.energy_j_mean, (0.0 + 100.0) / 2.0);        // ok instances only
  const GridPointStats& p1 = a.points[1];
  EXPECT_EQ(p1.n_done, 3u);
  EXPECT_DOUBLE_EQ(p1.r_min_bits.mean, 1e6);
  EXPECT_EQ(p1.r_min_bits.std, 0.0);
  EXPECT_EQ(p1.outage_fraction, 0.0);
  EXPECT_EQ(a.instances.status[7], -1);
  EXPECT_TRUE(std::isnan(a.instances.r_min_bits[7]));
  EXPECT_EQ(a.instances.seed[5], derive_seed(s.seed, 1));
  EXPECT_THROW((void)aggregate_sweep(s, std::vector<InstanceResult>(3), std::vector<char>(3)),
               SweepError);
}

TEST(SweepStats, FlownMeansAreOverTheSameInstancesAsThePlannedOnes) {
  TempDir dir("aggregate_fly");
  SweepSpec s = tiny(dir.path(), "monte_carlo: 4\ngrid:\n  payload.antennas: [12]\n");
  s.fly = true;
  std::vector<InstanceResult> results(4);
  const double planned[4] = {4e6, 2e6, 0.0, 0.0};
  const double flown[4] = {3.9e6, 2.1e6, 0.0, 0.0};
  for (std::size_t i = 0; i < 4; ++i) {
    results[i].mc_index = static_cast<std::int32_t>(i);
    results[i].r_min_bits = planned[i];
    results[i].flown_r_min_bits = flown[i];
    results[i].slots = 10;
  }
  // Unservable: nothing is planned or flown. Both means count it as 0 (it used to be left out
  // of the flown mean only, which then exceeded the planned one by a factor n / n_ok).
  results[2].status = InstanceStatus::plan_error;
  results[3].status = InstanceStatus::plan_error;
  const SweepAggregate a = aggregate_sweep(s, results, std::vector<char>(4, 1));
  const GridPointStats& p = a.points[0];
  EXPECT_DOUBLE_EQ(p.r_min_bits.mean, 6e6 / 4.0);
  EXPECT_DOUBLE_EQ(p.flown_r_min_bits.mean, 6e6 / 4.0);
  EXPECT_EQ(p.flown_r_min_bits.n, p.r_min_bits.n);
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
  // 0.001 Wh is a valid scenario that no plan can serve: a PlanError while running, which
  // is recorded and the sweep goes on (an invalid scenario is refused before anything runs).
  // table_fit: the first-principles pack of 0.001 Wh is refused up front (it cannot hold the
  // hover load above its cut-off).
  const SweepSpec s = tiny(dir.path(), R"(
scenario: {planner.algorithm: hover, radio.noise_power_dbm: -114, physics.power: table_fit}
monte_carlo: 3
grid:
  uav.battery_wh: [0.001, 45]
  payload.antennas: [12, 6]
)");
  const SweepOutcome o = run_sweep(s, dir.path() / "out", quiet(2));
  EXPECT_TRUE(o.complete);
  EXPECT_EQ(o.failed, 6u);  // 3 layouts x 2 antenna counts at 0.001 Wh
  H5Reader r(o.h5_path);
  const auto status = r.read_int("/instances/status");
  const auto reason = r.read_strings("/instances/reason");
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(status[i], static_cast<int>(InstanceStatus::plan_error));
    EXPECT_NE(reason[i].find("cannot power one slot"), std::string::npos) << reason[i];
  }
  for (std::size_t i = 6; i < 12; ++i) {
    EXPECT_EQ(status[i], 0);
    EXPECT_EQ(reason[i], "");
  }
  // A plan error delivers nothing: it counts as r_min = 0.
  EXPECT_EQ(r.read_int("/stats/n_infeasible"), (std::vector<std::int32_t>{3, 3, 0, 0}));
  EXPECT_EQ(r.read_int("/stats/n_failed"), (std::vector<std::int32_t>{0, 0, 0, 0}));
  EXPECT_EQ(r.read_int("/stats/n_ok"), (std::vector<std::int32_t>{0, 0, 3, 3}));
  EXPECT_EQ(r.read_double("/stats/outage_fraction"), (std::vector<double>{1, 1, 0, 0}));
  const auto mean = r.read_double("/stats/r_min_bits_mean");
  EXPECT_EQ(mean[0], 0.0);
  EXPECT_EQ(mean[1], 0.0);
  EXPECT_GT(mean[2], 0.0);
}

}  // namespace
}  // namespace skyrelay::cosim
