// A full disk while writing: every command exits 1 with a message naming the file and the
// system's reason, never crashes, leaves no temp file and keeps the previous good result.
// The disk is filled by a file size limit (RLIMIT_FSIZE, with SIGXFSZ ignored so a write fails
// with EFBIG as it would with ENOSPC), which needs no privileges.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cli.hpp"

namespace skyrelay::testing {
namespace {

namespace fs = std::filesystem;

/// skyrelay `args` with files limited to `kib` KiB.
Result limited(const std::string& args, int kib) {
  return shell("bash -c \"trap '' XFSZ; ulimit -f " + std::to_string(kib) + "; exec " +
               std::string(SKYRELAY_BIN) + " " + args + "\"");
}

/// Names in `dir` starting with '.': temp files and staging folders.
std::vector<std::string> hidden(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().front() == '.') out.push_back(e.path().string());
  }
  return out;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const char* kShortRun =
    " --set render.enabled=false --set physics.engine=kinematic --set physics.step_s=0.01"
    " --set physics.log_rate_hz=20 --set planner.algorithm=hover";

class FullDisk : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(temp_dir("full_disk"));
    const Result r = sh("run" + std::string(kShortRun) + " -q --out " + quote(*dir_ / "log"));
    ASSERT_EQ(r.code, 0) << r.out;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path log() { return *dir_ / "log" / "run.h5"; }

  /// The command failed as a full disk should make it fail, with nothing half-written left.
  static void expect_clean_failure(const Result& r, const fs::path& out,
                                   const std::string& reason = "File too large") {
    EXPECT_EQ(r.code, 1) << r.out;  // -1 would be a signal (the crash this guards against)
    EXPECT_NE(r.out.find(reason), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(out.string()), std::string::npos) << "names the file: " << r.out;
    EXPECT_TRUE(hidden(out).empty()) << hidden(out).front();
  }

  static fs::path* dir_;
};
fs::path* FullDisk::dir_ = nullptr;

TEST_F(FullDisk, RunExitsOneAndKeepsThePreviousLog) {
  const fs::path out = *dir_ / "run";
  ASSERT_EQ(sh("run" + std::string(kShortRun) + " -q --out " + quote(out)).code, 0);
  const std::string before = read_all(out / "run.h5");
  expect_clean_failure(limited("run" + std::string(kShortRun) +
                                   " --set physics.log_rate_hz=50 "
                                   "-q --out " +
                                   quote(out),
                               16),
                       out);
  EXPECT_EQ(read_all(out / "run.h5"), before);  // replaced only by a complete new log
}

TEST_F(FullDisk, ValidateExitsOneAndWritesNothing) {
  const fs::path out = *dir_ / "validate";
  expect_clean_failure(limited("validate --out " + quote(out), 16), out);
  EXPECT_FALSE(fs::exists(out / "validation.h5"));
}

TEST_F(FullDisk, SweepExitsOneAndCanBeResumedOnceThereIsRoom) {
  const fs::path out = *dir_ / "sweep";
  const fs::path file = *dir_ / "sweep.yaml";
  std::ofstream(file) << "grid:\n  planner.algorithm: [hover, circle]\nmonte_carlo: 2\n"
                         "scenario: {physics.engine: kinematic}\n";
  expect_clean_failure(limited("sweep " + quote(file) + " -q --out " + quote(out), 8), out);
  EXPECT_FALSE(fs::exists(out / "sweep.h5"));
  const Result again = sh("sweep " + quote(file) + " -q --out " + quote(out));
  EXPECT_EQ(again.code, 0) << again.out;
  EXPECT_TRUE(fs::exists(out / "sweep.h5"));
}

TEST_F(FullDisk, RenderOfAVideoFramesOrAStillExitsOneAndKeepsThePreviousVideo) {
  const fs::path out = *dir_ / "render";
  fs::create_directories(out);
  std::ofstream(out / "flight.mp4") << "the previous good video";
  const std::string common =
      "render " + quote(log()) + " -q --out " + quote(out) + " --size 320x240 --speed 20";
  // ffmpeg may exit 0 after "Error writing trailer": the cut file is caught by its structure.
  const Result video = limited(common, 4);
  if (video.out.find("ffmpeg not found") == std::string::npos) {
    expect_clean_failure(video, out, "incomplete");
    EXPECT_EQ(read_all(out / "flight.mp4"), "the previous good video");
  }
  expect_clean_failure(limited(common + " --video none", 4), out);
  EXPECT_FALSE(fs::exists(out / "frames"));
  expect_clean_failure(limited(common + " --still 5", 4), out);
}

}  // namespace
}  // namespace skyrelay::testing
