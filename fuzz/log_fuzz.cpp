// Fuzzes the run-log readers behind `skyrelay info` and `skyrelay render`: the input is the
// content of an HDF5 file, written to a temporary file and given to cosim::describe_log,
// cosim::describe_log_json and cosim::Replay (whose scene is then taken before the start,
// at the start, in the middle, at the end and after it). A bug is anything but a result or
// an H5Error: another exception, a crash, a hang, a sanitizer report, or JSON from
// describe_log_json that does not parse.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/replay.hpp"

namespace {

namespace cosim = skyrelay::cosim;
namespace fs = std::filesystem;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "log_fuzz: %s\n%s\n", what, detail.c_str());
  std::abort();
}

/// One temporary file per process, removed at exit.
struct TempLog {
  fs::path path =
      fs::temp_directory_path() / ("skyrelay-log-fuzz-" + std::to_string(::getpid()) + ".h5");
  ~TempLog() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

const fs::path& write_input(const std::uint8_t* data, std::size_t size) {
  static const TempLog temp;
  std::ofstream out(temp.path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) fail("cannot write the temporary file", temp.path.string());
  return temp.path;
}

template <typename F>
void expect_h5_error_only(const char* call, F&& f) {
  try {
    f();
  } catch (const cosim::H5Error&) {
    // the documented failure
  } catch (const std::exception& e) {
    std::fprintf(stderr, "log_fuzz: %s threw something other than H5Error\n", call);
    fail("what():", e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path& file = write_input(data, size);

  expect_h5_error_only("describe_log", [&] { (void)cosim::describe_log(file); });
  expect_h5_error_only("describe_log_json", [&] {
    const std::string json = cosim::describe_log_json(file);
    if (!nlohmann::json::accept(json)) fail("describe_log_json gave invalid JSON:", json);
  });
  expect_h5_error_only("Replay", [&] {
    const cosim::Replay replay(file);
    const double t0 = replay.start_s(), t1 = replay.end_s();
    for (const double t : {t0 - 1.0, t0, 0.5 * (t0 + t1), t1, t1 + 1.0}) {
      (void)replay.scene_at(t);
    }
  });
  return 0;
}
