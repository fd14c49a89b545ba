// Drives the skyrelay binary as a user would: exit codes, messages, files written.

#include "cli.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "skyrelay/cosim/h5.hpp"

namespace {

namespace fs = std::filesystem;

using skyrelay::testing::Result;
using skyrelay::testing::sh;
using skyrelay::testing::temp_dir;

const char* kFast =
    "--set physics.engine=kinematic --set physics.step_s=0.01 --set physics.log_rate_hz=5 "
    "--set render.enabled=false";

TEST(Cli, HelpDocumentsEveryCommandAndExitsZero) {
  const Result r = sh("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* word : {"run", "scenario", "info"})
    EXPECT_NE(r.out.find(word), std::string::npos);
  const Result run_help = sh("run --help");
  EXPECT_EQ(run_help.code, 0);
  for (const char* word : {"--set", "--out", "--json"}) {
    EXPECT_NE(run_help.out.find(word), std::string::npos) << word;
  }
}

TEST(Cli, BadUsageExitsTwo) {
  EXPECT_EQ(sh("").code, 2);
  EXPECT_EQ(sh("run --no-such-flag").code, 2);
  EXPECT_EQ(sh("frobnicate").code, 2);
}

TEST(Cli, BadScenarioExitsTwoNamingTheKeyAndWritesNothing) {
  const fs::path dir = temp_dir("bad");
  const Result r = sh("run --set uav.mass_kg=-1 --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("uav.mass_kg"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "run.h5"));
  fs::remove_all(dir);
}

TEST(Cli, InfeasibleRequestExitsOneWithAClearMessage) {
  const Result r = sh(std::string("run --set uav.battery_wh=0.01 ") + kFast + " --out " +
                      (temp_dir("infeasible") / "out").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("cannot"), std::string::npos) << r.out;
}

TEST(Cli, RunWritesLogAndJsonSummary) {
  const fs::path dir = temp_dir("run");
  const Result r = sh(std::string("run --json ") + kFast + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.contains("r_min_mbit")) << r.out;
  EXPECT_EQ(j["slots"], 223) << r.out;
  EXPECT_EQ(j["log"], (dir / "run.h5").string());
  ASSERT_TRUE(fs::exists(dir / "run.h5"));
  const Result info = sh("info " + (dir / "run.h5").string());
  EXPECT_EQ(info.code, 0);
  EXPECT_NE(info.out.find("r_min"), std::string::npos) << info.out;
  // The same summary as JSON: the headline numbers by layout key, agreeing with the run's.
  const Result info_json = sh("info --json " + (dir / "run.h5").string());
  ASSERT_EQ(info_json.code, 0) << info_json.out;
  const nlohmann::json ij = nlohmann::json::parse(info_json.out);
  EXPECT_EQ(ij["attributes"]["plan_attr.slots"], 223);
  EXPECT_EQ(ij["attributes"]["radio_attr.r_min_bits"], j["flown_r_min_bits"]) << info_json.out;
  fs::remove_all(dir);
}

TEST(Cli, InfoPrintsTheLayoutOrNeedsALog) {
  const Result layout = sh("info --layout");
  ASSERT_EQ(layout.code, 0) << layout.out;
  const nlohmann::json j = nlohmann::json::parse(layout.out);
  EXPECT_GT(j["entries"].size(), 80u);
  const Result none = sh("info");
  EXPECT_EQ(none.code, 2) << none.out;
  EXPECT_NE(none.out.find("--layout"), std::string::npos) << none.out;
}

TEST(Cli, JsonSummaryIsValidJsonWhateverThePath) {
  // A tab and a quote in the folder name: hand-written JSON broke on both.
  const fs::path dir = temp_dir("json\tpath\"q");
  const Result r = sh(std::string("run --json ") + kFast + " --out '" + dir.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["log"], (dir / "run.h5").string());
  fs::remove_all(dir);
}

TEST(Cli, ALogThatIsNotOneIsBadInputForInfoAndRender) {
  const fs::path dir = temp_dir("badlog");
  const fs::path bad = dir / "not_a_log.h5";
  std::ofstream(bad) << "garbage\n";
  for (const std::string& cmd :
       {"info " + bad.string(), "render " + bad.string() + " --out " + (dir / "r").string()}) {
    const Result r = sh(cmd);
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find(bad.string()), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir / "r")) << "nothing written";
  fs::remove_all(dir);
}

TEST(Cli, AnEmptyOutputFolderIsRefused) {
  // Run from an empty folder: an empty --out must not write into it.
  const fs::path dir = temp_dir("emptyout");
  std::ofstream(dir / "s.yaml") << "monte_carlo: 1\n";
  for (const std::string& args :
       {std::string("run --out '' ") + kFast, std::string("validate --out ''"),
        std::string("sweep s.yaml --out ''"), std::string("render x.h5 --out ''")}) {
    const Result r =
        skyrelay::testing::shell("cd '" + dir.string() + "' && " + SKYRELAY_BIN + " " + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
  }
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u) << "nothing written beside s.yaml";
  fs::remove_all(dir);
}

TEST(Cli, ScenarioShowRoundTripsThroughRun) {
  const fs::path dir = temp_dir("show");
  const Result shown = sh("scenario show --set payload.type=ris --set payload.elements=1000");
  ASSERT_EQ(shown.code, 0) << shown.out;
  EXPECT_NE(shown.out.find("elements: 1000"), std::string::npos) << shown.out;
  {
    std::ofstream f(dir / "resolved.yaml");
    f << shown.out;
  }
  // Loaded again, it is the same scenario: only the two keys differ from the defaults.
  const Result again = sh("scenario show --diff " + (dir / "resolved.yaml").string());
  const Result given =
      sh("scenario show --diff --set payload.type=ris --set payload.elements=1000");
  ASSERT_EQ(again.code, 0) << again.out;
  const auto values = [](const std::string& text) {
    std::string kept;  // the YAML without comments: the values
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      const auto hash = line.find('#');
      line = line.substr(0, hash);
      line.erase(line.find_last_not_of(' ') + 1);
      if (!line.empty()) kept += line + "\n";
    }
    return kept;
  };
  const Result full_again = sh("scenario show " + (dir / "resolved.yaml").string());
  EXPECT_EQ(values(full_again.out), values(shown.out));
  EXPECT_NE(given.out.find("elements: 1000"), std::string::npos) << given.out;
  EXPECT_EQ(given.out.find("battery_wh"), std::string::npos) << given.out;
  fs::remove_all(dir);
}

TEST(Cli, MissingFileExitsTwo) {
  const Result r = sh("run /no/such/scenario.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("scenario.yaml"), std::string::npos) << r.out;
}

}  // namespace

TEST(Cli, PropellerPrintsCoefficientsAndRejectsBadGeometryWithExitTwo) {
  const fs::path dir = temp_dir("propeller");
  {
    std::ofstream g(dir / "g.txt");
    g << "r/R c/R beta\n0.15 0.14 37.9\n0.5 0.195 24.7\n0.75 0.129 16.7\n1.0 0.04 11.5\n";
    std::ofstream bad(dir / "bad.csv");
    bad << "r/R,c/R,beta\n0.2,0.15,30\n0.5,oops,20\n";
  }
  const Result ok =
      sh("propeller " + (dir / "g.txt").string() + " --diameter-in 10 --rpm 6000 --json");
  EXPECT_EQ(ok.code, 0) << ok.out;
  const nlohmann::json pj = nlohmann::json::parse(ok.out);
  EXPECT_GT(pj["ct"].get<double>(), 0.0) << ok.out;
  EXPECT_EQ(pj["rpm"], 6000.0);
  const Result bad = sh("propeller " + (dir / "bad.csv").string() + " --diameter-in 10 --rpm 6000");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("bad.csv:3"), std::string::npos) << bad.out;
  EXPECT_EQ(sh("propeller " + (dir / "g.txt").string() + " --diameter-in 10 --rpm -5").code, 2);
  fs::remove_all(dir);
}
