// Fuzzes the sweep-file parser: the input is the text of a sweep file, given to
// cosim::parse_sweep (as `skyrelay sweep FILE` does after reading it). A bug is anything but
// a SweepSpec or a SweepError: another exception, a crash, a hang or a sanitizer report.
// A sweep that parses was validated whole, so its resolved YAML, hash and warnings must be
// producible and its first and last instances must resolve to scenarios.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "skyrelay/cosim/sweep.hpp"

namespace {

namespace cosim = skyrelay::cosim;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "sweep_fuzz: %s\n%s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cosim::SweepSpec spec;
  try {
    // A relative `base:` is looked up beside this (absent) folder, so nothing is found.
    spec = cosim::parse_sweep(text, "/nonexistent-sweep-folder/fuzz.yaml");
  } catch (const cosim::SweepError&) {
    return 0;  // the documented failure
  } catch (const std::exception& e) {
    fail("parse_sweep threw something other than SweepError:", e.what());
  }

  try {
    (void)spec.hash();
    (void)spec.resolved_yaml();
    (void)cosim::sweep_warnings(spec);
    const std::size_t g = spec.grid_points();
    if (g == 0 || spec.monte_carlo < 1) fail("a parsed sweep has no instances", spec.text);
    if (g <= cosim::kMaxJointlyValidatedPoints) {
      (void)cosim::instance_scenario(spec, 0, 0);
      (void)cosim::instance_scenario(spec, g - 1, spec.monte_carlo - 1);
    }
  } catch (const std::exception& e) {
    fail("a sweep that parsed cannot be used:", e.what());
  }
  return 0;
}
