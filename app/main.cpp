// skyrelay: plan, fly and log UAV-mounted RIS / full-duplex relay missions.
// Exit codes: 0 success, 2 bad usage or bad input, 1 failure while running.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace {

namespace sc = skyrelay::scenarios;
namespace cs = skyrelay::cosim;

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

sc::Scenario load(const std::string& file, const std::vector<std::string>& sets) {
  return file.empty() ? sc::load_default_scenario(sets) : sc::load_scenario_file(file, sets);
}

int cmd_run(const std::string& file, const std::vector<std::string>& sets, const std::string& out_dir,
            bool json, bool quiet) {
  const sc::Scenario scenario = load(file, sets);  // validated before any work
  const std::filesystem::path log_path = std::filesystem::path(out_dir) / "run.h5";
  if (!quiet && !json) {
    std::cerr << "skyrelay: running " << (file.empty() ? "the embedded default scenario" : file)
              << " -> " << log_path.string() << "\n";
  }
  const cs::RunRecord record = cs::run(scenario);
  cs::write_run_log(log_path, record);
  if (json) {
    std::cout << cs::summary_json(record, log_path) << "\n";
  } else if (!quiet) {
    std::cout << cs::summary_text(record) << "log              " << log_path.string() << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "skyrelay: co-simulation of flight physics and radio link for UAV-mounted relays.\n"
      "Plans a UAV-mounted RIS or full-duplex relay mission between ground nodes and a\n"
      "base station, flies it, evaluates the link at every step and logs it as HDF5."};
  app.set_version_flag("--version", std::string("skyrelay ") + cs::version());
  app.require_subcommand(1);

  std::string run_file, out_dir = "out";
  std::vector<std::string> run_sets;
  bool json = false, quiet = false;
  CLI::App* run = app.add_subcommand(
      "run", "Plan, fly and log a scenario (the embedded default if no FILE), write OUT/run.h5");
  run->add_option("FILE", run_file, "Scenario YAML file (keys absent from it keep their defaults)")
      ->check(CLI::ExistingFile);
  run->add_option("--set", run_sets, "Override a key: dotted.key=value (value parsed as YAML); repeatable")
      ->type_name("KEY=VALUE");
  run->add_option("--out", out_dir, "Output folder for run.h5")->capture_default_str();
  run->add_flag("--json", json, "Print the summary as one JSON object on stdout");
  run->add_flag("-q,--quiet", quiet, "Print nothing on success");

  CLI::App* scenario = app.add_subcommand("scenario", "Inspect scenario files");
  scenario->require_subcommand(1);
  std::string show_file;
  std::vector<std::string> show_sets;
  CLI::App* show = scenario->add_subcommand(
      "show", "Print the fully resolved scenario (every key, defaults and GN positions included)");
  show->add_option("FILE", show_file, "Scenario YAML file (default: the embedded default scenario)")
      ->check(CLI::ExistingFile);
  show->add_option("--set", show_sets, "Override a key: dotted.key=value; repeatable")
      ->type_name("KEY=VALUE");

  std::string info_file;
  CLI::App* info = app.add_subcommand("info", "Print a human summary of a run log");
  info->add_option("RUN_H5", info_file, "HDF5 log written by skyrelay run")
      ->required()
      ->check(CLI::ExistingFile);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }

  try {
    if (*run) return cmd_run(run_file, run_sets, out_dir, json, quiet);
    if (*show) {
      std::cout << sc::to_yaml(load(show_file, show_sets));
      return 0;
    }
    if (*info) {
      std::cout << cs::describe_log(info_file);
      return 0;
    }
  } catch (const sc::ScenarioError& e) {
    std::cerr << "skyrelay: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const skyrelay::planner::PlanError& e) {
    std::cerr << "skyrelay: cannot plan: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "skyrelay: failed: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitFailure;
}
