// `skyrelay sweep` as a user drives it: bad sweep files refused before anything runs, shards,
// merge, status, --json.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using skyrelay::testing::quote;
using skyrelay::testing::Result;
using skyrelay::testing::sh;
using skyrelay::testing::temp_dir;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

const char* kTiny = R"(name: tiny
scenario: {planner.algorithm: hover, radio.noise_power_dbm: -114}
monte_carlo: 3
seed: 7
grid:
  payload.antennas: [2, 6, 12]
)";

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}

struct BadSweep {
  const char* name;
  const char* text;
  const char* message;  // must appear, with the file name
};

TEST(SweepCli, BadSweepFilesExitTwoNamingFileLineAndKeyAndWriteNothing) {
  const fs::path dir = temp_dir("sweep_bad");
  const BadSweep cases[] = {
      {"typo", "monte_carlo: 2\ngrid:\n  payload.antenas: [2, 4]\n",
       ":3: grid: payload.antenas: unknown key; did you mean `payload.antennas`?"},
      {"value", "grid:\n  payload.antennas: [2, four]\n",
       ":2: grid: payload.antennas: expected an integer"},
      {"case", "grid:\n  method: [{label: a, planner.algorithm: circel}]\n",
       ":2: grid.method[0] (a): planner.algorithm:"},
      {"tiny_step", "grid:\n  payload.elements: {start: 600, stop: 1600, step: 1e-300}\n",
       ":2: grid.payload.elements: the range 600 .. 1600 step 1e-300 has 1e+303 values"},
      {"duplicate", "grid:\n  payload.antennas: [2, 4]\n  payload.antennas: [6]\n",
       ":3: grid.payload.antennas: duplicate key (first at line 2)"},
      {"mc", "monte_carlo: many\n",
       ":1: monte_carlo: expected an integer in [1, 1000000], got many"},
      {"seed", "seed: abc\n", ":1: seed: expected an integer"},
      {"fly", "fly: maybe\n", ":1: fly: expected true or false, got maybe"},
      {"key", "gird: {payload.antennas: [2]}\n", ":1: unknown sweep key 'gird'"},
      {"base", "base: missing.yaml\n", ":1: base:"},
  };
  for (const BadSweep& c : cases) {
    const fs::path file = write(dir, std::string(c.name) + ".yaml", c.text);
    const fs::path out = dir / (std::string(c.name) + "_out");
    const Result r = sh("sweep '" + file.string() + "' --out '" + out.string() + "'");
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.out;
    EXPECT_TRUE(has(r.out, file.string() + c.message)) << c.name << ": " << r.out;
    EXPECT_FALSE(fs::exists(out)) << c.name << ": wrote " << out;
  }
}

TEST(SweepCli, BadOptionsExitTwoWithShortMessages) {
  const fs::path dir = temp_dir("sweep_opts");
  const fs::path file = write(dir, "tiny.yaml", kTiny);
  const std::string base = "sweep '" + file.string() + "' --out '" + (dir / "out").string() + "' ";
  const Result mc = sh(base + "--mc 0");
  EXPECT_EQ(mc.code, 2) << mc.out;
  EXPECT_TRUE(has(mc.out, "--mc: expected an integer in [1, 1000000], got 0")) << mc.out;
  EXPECT_LT(mc.out.size(), 200u) << "no 309-digit range: " << mc.out;
  for (const char* bad :
       {"--shard 4/4", "--shard x", "--tasks 4", "--slurm --time soon", "--slurm --shard 0/2"}) {
    const Result r = sh(base + bad);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_EQ(sh("sweep").code, 2);
  EXPECT_EQ(sh("sweep merge '" + (dir / "nowhere").string() + "'").code, 2);
  EXPECT_EQ(sh("sweep status '" + (dir / "nowhere").string() + "'").code, 2);
}

TEST(SweepCli, PinnedLayoutsWarn) {
  const fs::path dir = temp_dir("sweep_pinned");
  const fs::path pinned = write(dir, "p.yaml", R"(scenario:
  planner.algorithm: hover
  ground_nodes.positions_m: [[10, 20], [300, 40]]
monte_carlo: 3
)");
  const Result r = sh("sweep '" + pinned.string() + "' --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "warning: " + pinned.string() + ": monte_carlo: 3 layouts over pinned"))
      << r.out;
}

TEST(SweepCli, ShardsMergeAndStatusAgreeWithTheOneMachineRun) {
  const fs::path dir = temp_dir("sweep_shards");
  const fs::path file = write(dir, "tiny.yaml", kTiny);
  const std::string f = quote(file);
  const Result whole = sh("sweep " + f + " --out '" + (dir / "one").string() + "' --json");
  ASSERT_EQ(whole.code, 0) << whole.out;
  const json w = json::parse(whole.out);
  EXPECT_EQ(w["instances"], 9);
  EXPECT_EQ(w["complete"], true);

  const std::string out = quote(dir / "sharded");
  const Result s0 = sh("sweep " + f + " --out " + out + " --shard 0/2 --json");
  ASSERT_EQ(s0.code, 0) << s0.out;
  const json j0 = json::parse(s0.out);
  EXPECT_EQ(j0["instances"], 5);  // 9 instances dealt over 2 shards
  EXPECT_EQ(j0["shard"], "0/2");
  EXPECT_TRUE(j0["results"].is_null());

  // Half done: merge writes a partial sweep.h5, says what is missing and exits 1.
  const Result partial = sh("sweep merge " + out);
  EXPECT_EQ(partial.code, 1) << partial.out;
  EXPECT_TRUE(has(partial.out, "4 of 9 instances missing")) << partial.out;
  EXPECT_TRUE(has(partial.out, "(shard 1/2: 4)")) << partial.out;
  const Result st = sh("sweep status " + out + " --json");
  ASSERT_EQ(st.code, 0) << st.out;
  const json sj = json::parse(st.out);
  EXPECT_EQ(sj["done"], 5);
  EXPECT_EQ(sj["shard_count"], 2);
  EXPECT_EQ(sj["shards"][1]["done"], 0);
  EXPECT_EQ(sj["merged"], false);

  ASSERT_EQ(sh("sweep " + f + " --out " + out + " --shard 1/2 -q").code, 0);
  const Result merged = sh("sweep merge " + out + " --json");
  ASSERT_EQ(merged.code, 0) << merged.out;
  const json m = json::parse(merged.out);
  EXPECT_EQ(m["complete"], true);
  EXPECT_EQ(m["journals"], 2);
  const Result text = sh("sweep status " + out);
  EXPECT_TRUE(has(text.out, "9 of 9 done")) << text.out;
  EXPECT_TRUE(has(text.out, "complete")) << text.out;
  // The h5 files hold the same results: h5diff ignores nothing but the wall times here.
  const Result diff = skyrelay::testing::shell("h5diff -q '" + (dir / "one" / "sweep.h5").string() +
                                               "' '" + (dir / "sharded" / "sweep.h5").string() +
                                               "' /stats/r_min_bits_mean");
  EXPECT_EQ(diff.code, 0) << diff.out;
}

TEST(SweepCli, AMergeThatWouldLoseResultsExitsTwoAndKeepsTheCompleteFile) {
  const fs::path dir = temp_dir("sweep_keep");
  const std::string f = quote(write(dir, "tiny.yaml", kTiny));
  const fs::path out = dir / "out";
  for (const char* shard : {"0/2", "1/2"}) {
    ASSERT_EQ(sh("sweep " + f + " --out " + quote(out) + " --shard " + shard + " -q").code, 0);
  }
  ASSERT_EQ(sh("sweep merge " + quote(out)).code, 0);
  const auto size = fs::file_size(out / "sweep.h5");
  const auto mtime = fs::last_write_time(out / "sweep.h5");
  fs::remove_all(out / "shards");
  const Result again = sh("sweep merge " + quote(out));
  EXPECT_EQ(again.code, 2) << again.out;
  EXPECT_TRUE(has(again.out, "sweep.h5: kept: it holds 9 of 9 instances done")) << again.out;
  EXPECT_EQ(fs::file_size(out / "sweep.h5"), size);
  EXPECT_EQ(fs::last_write_time(out / "sweep.h5"), mtime);
  const Result st = sh("sweep status " + quote(out));
  EXPECT_TRUE(has(st.out, "sweep.h5         complete")) << st.out;
}

}  // namespace
