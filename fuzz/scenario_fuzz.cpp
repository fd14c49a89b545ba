// Fuzzes the scenario loader: the input is the text of a scenario file, given to
// scenarios::load_scenario. A bug is anything but a clean load or a ScenarioError: another
// exception, a crash, a hang or a sanitizer report. A scenario that loads must also round
// trip: to_yaml of it loads again, and to_yaml of that is the same text. The annotated
// output of `skyrelay scenario show` (to_yaml with the key origins) is produced too.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "skyrelay/scenarios/scenario.hpp"

namespace {

namespace sc = skyrelay::scenarios;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "scenario_fuzz: %s\n%s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sc::Scenario s;
  sc::KeyOrigins origins;
  try {
    s = sc::load_scenario(text, "fuzz.yaml", {}, &origins);
  } catch (const sc::ScenarioError&) {
    return 0;  // the documented failure
  } catch (const std::exception& e) {
    fail("load_scenario threw something other than ScenarioError:", e.what());
  }

  std::string first, second;
  try {
    (void)sc::to_yaml(s, origins, false);
    (void)sc::to_yaml(s, origins, true);
    first = sc::to_yaml(s);
    second = sc::to_yaml(sc::load_scenario(first, "round-trip.yaml"));
  } catch (const std::exception& e) {
    fail("a loaded scenario does not load again from its to_yaml:", e.what());
  }
  if (first != second) fail("to_yaml(load_scenario(to_yaml(s))) != to_yaml(s):", first);
  return 0;
}
