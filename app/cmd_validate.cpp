// skyrelay validate: physics vs the analytic power models on canonical manoeuvres and a steady
// level-flight speed sweep per vehicle.

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "skyrelay/cosim/validation.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::app {

Command add_validate_command(CLI::App& app) {
  struct Opts {
    std::string out_dir = "out";
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "validate",
      "Fly canonical manoeuvres (hover with payload variants and winds, cruise, circle, square "
      "with stops, climb and descent) in the rigid-body physics and a 0-20 m/s level-flight speed "
      "sweep per vehicle; compare with the paper's, the kinematic and Zeng's power model; writes "
      "OUT/validation.h5. --set uav.vehicle=NAME sweeps only that vehicle (the manoeuvres always "
      "fly the paper's vehicle for their payload)");
  sub->add_option("--out", o->out_dir, "Output folder for validation.h5")
      ->capture_default_str()
      ->check(non_empty_folder());
  add_set_option(sub, o->sets);
  return {sub, [o] {
            const auto t0 = std::chrono::steady_clock::now();
            const cosim::ValidationReport report = cosim::run_validation(o->sets);
            const std::filesystem::path file = std::filesystem::path(o->out_dir) / "validation.h5";
            cosim::write_validation_log(file, report.manoeuvres, report.sweeps, report.statics);
            std::cout << cosim::validation_report_text(report);
            const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - t0;
            std::cout << "log: " << file.string() << " (" << wall.count() << " s wall time)\n";
            return 0;
          }};
}

}  // namespace skyrelay::app
