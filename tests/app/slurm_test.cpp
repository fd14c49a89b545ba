// `skyrelay sweep --slurm` against a real single-node Slurm (scripts/slurm-local): a job
// array of shards plus a merge job gives the sweep.h5 of a one-machine run; a cancelled task
// is resubmitted alone. Skips, saying why, only where slurmctld cannot start.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "../cosim/sweep_contents.hpp"
#include "cli.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using skyrelay::testing::Result;
Result sh(const std::string& command) {
  return skyrelay::testing::shell(command);
}

std::string source_dir() {
  const char* s = std::getenv("SKYRELAY_SOURCE_DIR");
  return s ? s : ".";
}

/// Runs skyrelay from the source folder, so the sweep file path recorded in sweep.h5 is
/// the same relative path for the local run and for the jobs (which --chdir there).
Result skyrelay(const std::string& args) {
  return sh("cd '" + source_dir() + "' && '" + SKYRELAY_BIN + "' " + args);
}

/// Waits until none of `job_ids` is in the queue; false on timeout.
bool wait_for_queue(const std::vector<std::string>& job_ids, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    bool any = false;
    for (const auto& id : job_ids) {
      const Result q = sh("squeue -h -r -j " + id + " -o %i");
      any = any || (q.code == 0 && !q.out.empty());
    }
    if (!any) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  return false;
}

class SlurmSweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Result status = sh("'" + source_dir() + "/scripts/slurm-local' status");
    started_here_ = status.code != 0;
    const Result start = sh("'" + source_dir() + "/scripts/slurm-local' start");
    if (start.code != 0) skip_reason_ = "slurmctld cannot start here: " + start.out;
  }
  static void TearDownTestSuite() {
    if (started_here_ && skip_reason_.empty())
      (void)sh("'" + source_dir() + "/scripts/slurm-local' stop");
  }
  void SetUp() override {
    if (!skip_reason_.empty()) GTEST_SKIP() << skip_reason_;
  }
  static inline bool started_here_ = false;
  static inline std::string skip_reason_;
};

TEST_F(SlurmSweep, JobArrayPlusMergeEqualsTheLocalSweepAndACancelledTaskIsResubmitted) {
  const fs::path root =
      fs::temp_directory_path() / ("skyrelay_slurm_test_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const std::string sweep = "scenarios/paper/fig3_ris_elements.yaml --mc 2";
  const fs::path local = root / "local", cluster = root / "cluster";

  const Result l = skyrelay("sweep " + sweep + " --out '" + local.string() + "' -q");
  ASSERT_EQ(l.code, 0) << l.out;

  // One task at a time (each asks for every core), so tasks 1-3 are still pending when
  // task 3 is cancelled.
  const std::string cpus = std::to_string(std::max(1u, std::thread::hardware_concurrency()));
  const std::string submit = "sweep " + sweep + " --out '" + cluster.string() +
                             "' --slurm --tasks 4 --cpus-per-task " + cpus + " --json";
  const Result first = skyrelay(submit);
  ASSERT_EQ(first.code, 0) << first.out;
  const json j1 = json::parse(first.out);
  EXPECT_EQ(j1["submitted_shards"], json::array({0, 1, 2, 3}));
  const std::string array1 = j1["array_job_id"], merge1 = j1["merge_job_id"];
  ASSERT_FALSE(array1.empty());
  const Result cancel = sh("scancel " + array1 + "_3");
  ASSERT_EQ(cancel.code, 0) << cancel.out;

  ASSERT_TRUE(wait_for_queue({array1}, 120.0)) << sh("squeue").out;
  // The merge waits for an array that can no longer succeed: nothing was merged.
  EXPECT_FALSE(fs::exists(cluster / "sweep.h5"));
  const Result st = skyrelay("sweep status '" + cluster.string() + "' --json");
  ASSERT_EQ(st.code, 0) << st.out;
  const json s1 = json::parse(st.out);
  EXPECT_EQ(s1["shard_count"], 4);
  EXPECT_EQ(s1["shards"][3]["done"], 0);
  EXPECT_EQ(s1["shards"][0]["done"], s1["shards"][0]["total"]);

  // Rerunning the command resubmits shard 3 only and replaces the stranded merge job.
  const Result second = skyrelay(submit);
  ASSERT_EQ(second.code, 0) << second.out;
  const json j2 = json::parse(second.out);
  EXPECT_EQ(j2["submitted_shards"], json::array({3}));
  EXPECT_EQ(j2["cancelled"], json::array({merge1}));
  const std::string array2 = j2["array_job_id"], merge2 = j2["merge_job_id"];
  ASSERT_TRUE(wait_for_queue({array2, merge2}, 120.0)) << sh("squeue").out;

  ASSERT_TRUE(fs::exists(cluster / "sweep.h5"))
      << sh("cat '" + cluster.string() + "'/slurm/*.out").out;
  const auto a = skyrelay::cosim::testing::contents(local / "sweep.h5");
  const auto b = skyrelay::cosim::testing::contents(cluster / "sweep.h5");
  EXPECT_EQ(a.size(), b.size());
  for (const auto& [k, v] : a) {
    ASSERT_TRUE(b.count(k)) << k;
    EXPECT_TRUE(v == b.at(k)) << "differs: " << k;
  }
  const json s2 = json::parse(skyrelay("sweep status '" + cluster.string() + "' --json").out);
  EXPECT_EQ(s2["done"], s2["instances"]);
  EXPECT_EQ(s2["merged"], true);
  // A finished sweep submits nothing.
  const json j3 = json::parse(skyrelay(submit).out);
  EXPECT_EQ(j3["nothing_to_do"], true);
  EXPECT_EQ(j3["array_job_id"], "");
  fs::remove_all(root);
}

TEST_F(SlurmSweep, ArrayIsCappedAtTheClustersMaxArraySize) {
  // scripts/slurm-local configures MaxArraySize=1001; Fig. 3 at 20 layouts has 2520 instances.
  const fs::path out =
      fs::temp_directory_path() / ("skyrelay_slurm_cap_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const Result r = skyrelay("sweep scenarios/paper/fig3_ris_elements.yaml --mc 20 --out '" +
                            out.string() + "' --slurm --tasks 2000 --dry-run --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["max_array_size"], 1001);
  EXPECT_EQ(j["tasks"], 1001);
  EXPECT_EQ(j["array_job_id"], "");
  EXPECT_TRUE(fs::exists(out / "slurm" / "sweep.sbatch"));
  fs::remove_all(out);
}

}  // namespace
