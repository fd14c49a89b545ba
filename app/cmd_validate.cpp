// skyrelay validate: physics vs the analytic power models on canonical manoeuvres.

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
      "Fly canonical manoeuvres (hover, cruise, circle, square with stops) in the rigid-body "
      "physics; compare their energy with the paper's and the kinematic power model; writes "
      "OUT/validation.h5");
  sub->add_option("--out", o->out_dir, "Output folder for validation.h5")->capture_default_str();
  add_set_option(sub, o->sets);
  return {sub, [o] {
            const scenarios::Scenario base = scenarios::load_default_scenario(o->sets);
            const auto results = cosim::validate(cosim::canonical_manoeuvres(base));
            const std::filesystem::path file = std::filesystem::path(o->out_dir) / "validation.h5";
            cosim::write_validation_log(file, results);
            std::cout << cosim::validation_table(results) << "log: " << file.string() << "\n";
            return 0;
          }};
}

}  // namespace skyrelay::app
