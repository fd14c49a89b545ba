// Drives the skyrelay binary as a user would: exit codes, messages, files written.

#include "cli.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "skyrelay/cosim/h5.hpp"

namespace {

namespace fs = std::filesystem;

using skyrelay::testing::Result;
using skyrelay::testing::sh;
using skyrelay::testing::temp_dir;

const char* kFast =
    "--set physics.engine=kinematic --set physics.step_s=0.01 --set physics.log_rate_hz=5 "
    "--set render.enabled=false --set planner.algorithm=hover";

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
  // Hovering spends the whole budget: N = N_max (the usable pack energy less the 10 % reserve
  // over the vehicle's own hover power).
  EXPECT_EQ(j["slots"], j["max_slots"]) << r.out;
  EXPECT_EQ(j["log"], (dir / "run.h5").string());
  ASSERT_TRUE(fs::exists(dir / "run.h5"));
  const Result info = sh("info " + (dir / "run.h5").string());
  EXPECT_EQ(info.code, 0);
  EXPECT_NE(info.out.find("r_min"), std::string::npos) << info.out;
  // The same summary as JSON: the headline numbers by layout key, agreeing with the run's.
  const Result info_json = sh("info --json " + (dir / "run.h5").string());
  ASSERT_EQ(info_json.code, 0) << info_json.out;
  const nlohmann::json ij = nlohmann::json::parse(info_json.out);
  EXPECT_EQ(ij["attributes"]["plan_attr.slots"], j["slots"]);
  EXPECT_EQ(ij["attributes"]["radio_attr.r_min_bits"], j["flown_r_min_bits"]) << info_json.out;
  fs::remove_all(dir);
}

// The search over N on one thread or several plans the same flight.
TEST(Cli, RunPlansTheSameWithAnyThreadCount) {
  std::string r_min;
  for (const char* threads : {"1", "2"}) {
    const fs::path dir = temp_dir(std::string("threads") + threads);
    const Result r = sh(std::string("run --json ") + kFast +
                        " --set planner.algorithm=alg1 --set ground_nodes.count=3"
                        " --set area.side_m=300 --set uav.battery_wh=10"
                        " --set planner.outer_iterations=2 --threads " +
                        threads + " --out " + dir.string());
    ASSERT_EQ(r.code, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const std::string here = j["r_min_bits"].dump() + " " + j["slots"].dump();
    if (r_min.empty()) r_min = here;
    EXPECT_EQ(here, r_min) << threads;
    fs::remove_all(dir);
  }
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

TEST(Cli, ALogThatCrashesTheHdf5LibraryIsBadInputNotACrash) {
  // Found by mutating run logs: libhdf5 1.10.8 dies on these (SIGSEGV or abort) while listing
  // a group or reading an attribute. info and render read a log in a child process first.
  const char* src = std::getenv("SKYRELAY_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  const fs::path faults = fs::path(src) / "tests/app/data/hdf5_faults";
  const fs::path dir = temp_dir("hdf5faults");
  int refused = 0;
  for (const auto& e : fs::directory_iterator(faults)) {
    const std::string file = e.path().string();
    for (const std::string& cmd :
         {"info " + file, "info --json " + file,
          "render " + file + " --still 1 --size 64x48 --out " + (dir / "r").string()}) {
      const Result r = sh(cmd);
      // Some readers do not reach the faulty part and refuse or draw the file normally.
      ASSERT_TRUE(r.code == 0 || r.code == 2) << cmd << ": exit " << r.code << "\n" << r.out;
      if (r.code == 2) {
        EXPECT_NE(r.out.find(file), std::string::npos) << r.out;
        if (r.out.find("the HDF5 library crashed reading it") != std::string::npos) ++refused;
      }
    }
  }
  EXPECT_GE(refused, 4) << "each file crashes the library in at least one reader";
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

// ---------------------------------------------------------------- skyrelay render

/// `skyrelay render ARGS`. Mesa and LLVM keep a few allocations until exit; under the asan
/// preset LeakSanitizer would fail the process for them, so it gets the render tests'
/// suppressions (which name those libraries only; ignored by other builds).
Result render(const std::string& args) {
  std::string env;
  if (const char* src = std::getenv("SKYRELAY_SOURCE_DIR")) {
    env = "LSAN_OPTIONS=suppressions=" +
          skyrelay::testing::quote(fs::path(src) / "tests" / "render" / "lsan.supp") + " ";
  }
  return skyrelay::testing::shell(env + SKYRELAY_BIN + " render " + args);
}

/// A short logged flight to render (kinematic, a small battery: about 14 s).
fs::path render_log(const fs::path& dir) {
  // The paper's model: a 3 Wh pack of the vehicle's own would sag to its cut-off at hover.
  const Result r = sh(std::string("run ") + kFast +
                      " --set uav.battery_wh=3 --set planner.power_model=paper -q --out " +
                      skyrelay::testing::quote(dir));
  EXPECT_EQ(r.code, 0) << r.out;
  return dir / "run.h5";
}

/// Skips the test when this skyrelay was built without rendering.
#define SKIP_WITHOUT_RENDERING(log)                                                          \
  do {                                                                                       \
    const Result probe = render((log).string() + " --out " +                                 \
                                ((log).parent_path() / "probe").string() + " --still 0 -q"); \
    if (probe.out.find("rendering is unavailable") != std::string::npos) {                   \
      GTEST_SKIP() << "built without rendering";                                             \
    }                                                                                        \
    fs::remove_all((log).parent_path() / "probe");                                           \
  } while (false)

bool have_ffmpeg() {
  return skyrelay::testing::shell("command -v ffmpeg").code == 0;
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

const char* kSmallVideo = " --size 320x180 --fps 2 --speed 7";  // a frame every 3.5 s of flight

TEST(Cli, RenderWritesTheVideoAloneUnlessFramesAreKeptAndNamesEveryOutput) {
  const fs::path dir = temp_dir("render_video");
  const fs::path log = render_log(dir / "run");
  SKIP_WITHOUT_RENDERING(log);
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg not on PATH";
  // Default: the frames go straight to ffmpeg; only the video is written.
  const fs::path out = dir / "video";
  const Result r = render(log.string() + " --out " + out.string() + kSmallVideo);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(entries(out), std::vector<std::string>{"flight.mp4"}) << "no frames, no temporary";
  EXPECT_GT(fs::file_size(out / "flight.mp4"), 1000u);
  EXPECT_NE(r.out.find("wrote " + (out / "flight.mp4").string()), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("wrote " + (out / "frames").string()), std::string::npos) << r.out;
  // --frames keeps them too, and says so.
  const Result k = render(log.string() + " --out " + out.string() + kSmallVideo + " --frames");
  ASSERT_EQ(k.code, 0) << k.out;
  EXPECT_EQ(entries(out), (std::vector<std::string>{"flight.mp4", "frames"}));
  const auto frames = entries(out / "frames");
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.front(), "frame_000000.png");
  EXPECT_NE(k.out.find("wrote " + (out / "flight.mp4").string()), std::string::npos) << k.out;
  EXPECT_NE(k.out.find("wrote " + (out / "frames").string() + "/ (" +
                       std::to_string(frames.size()) + " PNG frames"),
            std::string::npos)
      << k.out;
  fs::remove_all(dir);
}

TEST(Cli, RenderReplacesPlantedSymlinksWithoutFollowingThem) {
  // Symlinks planted where the outputs go, pointing at files and a folder of someone else's:
  // the outputs replace the links, what they point to stays as it was.
  const fs::path dir = temp_dir("render_links");
  const fs::path log = render_log(dir / "run");
  SKIP_WITHOUT_RENDERING(log);
  const fs::path victim = dir / "victim", out = dir / "out";
  fs::create_directories(victim);
  fs::create_directories(out);
  std::ofstream(victim / "a.txt") << "keep me\n";
  std::ofstream(victim / "b.txt") << "keep me too\n";
  fs::create_symlink(victim / "a.txt", out / "flight.mp4");
  fs::create_symlink(victim / "b.txt", out / "still_top_5.0s.png");
  fs::create_symlink(victim, out / "frames");
  ASSERT_EQ(render(log.string() + " --out " + out.string() + kSmallVideo + " --frames -q").code, 0);
  ASSERT_EQ(
      render(log.string() + " --out " + out.string() + " --size 320x180 --camera top --still 5 -q")
          .code,
      0);
  auto text = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(text(victim / "a.txt"), "keep me\n");
  EXPECT_EQ(text(victim / "b.txt"), "keep me too\n");
  EXPECT_EQ(entries(victim), (std::vector<std::string>{"a.txt", "b.txt"}));
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(out / "still_top_5.0s.png")));
  EXPECT_TRUE(fs::is_directory(fs::symlink_status(out / "frames")));
  EXPECT_FALSE(entries(out / "frames").empty());
  if (have_ffmpeg()) {
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(out / "flight.mp4")));
  }
  for (const std::string& e : entries(out)) {
    EXPECT_EQ(e.find(".skyrelay-render-"), std::string::npos) << "temporary left: " << e;
  }
  fs::remove_all(dir);
}

TEST(Cli, RenderFramesReplaceOldFramesAndKeepOtherFiles) {
  // Without a video the frames are the output. A frames folder from before keeps what is not
  // a frame; frames beyond the new count are gone.
  const fs::path dir = temp_dir("render_frames");
  const fs::path log = render_log(dir / "run");
  SKIP_WITHOUT_RENDERING(log);
  const fs::path out = dir / "out";
  fs::create_directories(out / "frames");
  std::ofstream(out / "frames" / "notes.txt") << "mine\n";
  std::ofstream(out / "frames" / "frame_999999.png") << "old\n";
  const Result r = render(log.string() + " --out " + out.string() + kSmallVideo + " --video none");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto names = entries(out / "frames");
  EXPECT_TRUE(std::count(names.begin(), names.end(), "notes.txt") == 1);
  EXPECT_TRUE(std::count(names.begin(), names.end(), "frame_999999.png") == 0);
  EXPECT_EQ(names.front(), "frame_000000.png");
  EXPECT_EQ(entries(out), std::vector<std::string>{"frames"});  // no video, no temporary
  EXPECT_NE(r.out.find("wrote " + (out / "frames").string() + "/"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(Cli, RenderRefusesBadInputBeforeWritingAnything) {
  const fs::path dir = temp_dir("render_bad");
  const fs::path log = render_log(dir / "run");
  SKIP_WITHOUT_RENDERING(log);
  const fs::path out = dir / "out";
  for (const std::string& args :
       {std::string(" --extent sideways --camera top --still 5"), std::string(" --still 1e6"),
        std::string(" --from 100 --to 50"), std::string(" --size 10x10 --still 5"),
        std::string(" --camera side"), std::string(" --frames=maybe")}) {
    const Result r = render(log.string() + " --out " + out.string() + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_FALSE(fs::exists(out)) << args << ": nothing written";
  }
  fs::remove_all(dir);
}

TEST(Cli, RenderStillOfTheWholeAreaNamesItsFile) {
  const fs::path dir = temp_dir("render_still");
  const fs::path log = render_log(dir / "run");
  SKIP_WITHOUT_RENDERING(log);
  const fs::path out = dir / "out";
  for (const char* extent : {"flight", "full"}) {
    const Result r = render(log.string() + " --out " + out.string() +
                            " --size 640x360 --camera top --extent " + extent + " --still 5");
    ASSERT_EQ(r.code, 0) << r.out;
    const fs::path still = out / "still_top_5.0s.png";
    EXPECT_NE(r.out.find("wrote " + still.string()), std::string::npos) << r.out;
    std::ifstream in(still, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  }
  EXPECT_EQ(entries(out), std::vector<std::string>{"still_top_5.0s.png"});
  fs::remove_all(dir);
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

TEST(Cli, VehicleListsEveryVehicleAndShowsEachResolvedWithoutOverlappingRotors) {
  const Result list = sh("vehicle list");
  ASSERT_EQ(list.code, 0) << list.out;
  for (const char* name : {"at4130", "mn505s", "zeng2019"}) {
    EXPECT_NE(list.out.find(name), std::string::npos) << list.out;
    const Result text = sh(std::string("vehicle show ") + name);
    EXPECT_EQ(text.code, 0) << text.out;
    EXPECT_NE(text.out.find("radius_m:"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("side_m:"), std::string::npos) << text.out;
    const Result json = sh(std::string("vehicle show ") + name + " --json");
    ASSERT_EQ(json.code, 0) << json.out;
    const nlohmann::json j = nlohmann::json::parse(json.out);
    EXPECT_EQ(j["name"], name);
    const double radius = j["rotor"]["radius_m"].get<double>();
    const double side = j["frame"]["side_m"].get<double>();
    EXPECT_LE(2.0 * radius, side) << name << ": adjacent discs overlap";
    EXPECT_NEAR(j["rotor"]["tip_clearance_m"].get<double>(), side - 2.0 * radius, 1e-12);
    EXPECT_EQ(j["battery"]["full_v_per_cell"].get<double>(), 4.2);
  }
  const Result unknown = sh("vehicle show nosuch");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.out.find("mn505s"), std::string::npos) << unknown.out;  // lists the names
}

TEST(Cli, ThrustStandPrintsTheManufacturersColumnsForEveryVehicle) {
  for (const char* name : {"at4130", "mn505s", "zeng2019"}) {
    const Result r = sh(std::string("thrust-stand ") + name + " --voltage 24 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["rows"].size(), 10u) << r.out;
    for (const char* key :
         {"throttle", "rpm", "thrust_g", "torque_nm", "current_a", "power_w", "g_per_w"}) {
      EXPECT_TRUE(j["rows"][0].contains(key)) << key;
    }
    EXPECT_EQ(j["rows"][9]["throttle"], 1.0);
    EXPECT_GT(j["rows"][9]["thrust_g"].get<double>(), j["rows"][0]["thrust_g"].get<double>());
  }
  EXPECT_EQ(sh("thrust-stand at4130 --voltage -3").code, 2);
  EXPECT_EQ(sh("thrust-stand nosuch").code, 2);
}

TEST(Cli, AGaleHoverThatEmptiesThePackInTheAirEndsCrashedWithExitThreeNeverCompleted) {
  // Issue 24's repro: a physics-priced hover in a 20 m/s gale with turbulence. It used to end
  // battery_depleted at 99.9 m with exit 0. Now the failsafe lands at the critical level and the
  // pack is cut off on the way down: crashed, cause battery, exit 3, events in --json.
  const fs::path dir = temp_dir("gale");
  const Result r =
      sh("run --json --set planner.algorithm=hover --set planner.power_model=physics "
         "--set environment.wind_speed_mps=20 --set environment.turbulence=true "
         "--set render.enabled=false --set physics.log_rate_hz=5 --out " +
         dir.string());
  EXPECT_EQ(r.code, 3) << r.out;
  const auto brace = r.out.find('{');
  ASSERT_NE(brace, std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out.substr(brace, r.out.rfind('}') - brace + 1));
  EXPECT_EQ(j["outcome"], "crashed");
  EXPECT_EQ(j["crash_cause"], "battery");
  EXPECT_EQ(j["failsafe_action"], "land");
  EXPECT_GT(j["failsafe_low_s"].get<double>(), 0.0);
  EXPECT_GT(j["failsafe_critical_s"].get<double>(), j["failsafe_low_s"].get<double>());
  EXPECT_GT(j["outcome_time_s"].get<double>(), j["failsafe_critical_s"].get<double>());
  EXPECT_TRUE(fs::exists(dir / "run.h5"));  // a crash still writes its log
  fs::remove_all(dir);
}
