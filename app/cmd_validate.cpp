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
            // uav.vehicle selects the sweep only: the default scenario's payload need not be
            // liftable by that vehicle (zeng2019 cannot carry the FDR), so it is not applied.
            std::vector<std::string> sets;
            std::string vehicle;
            const std::string key = "uav.vehicle=";
            for (const std::string& s : o->sets) {
              if (s.rfind(key, 0) == 0) {
                vehicle = s.substr(key.size());
              } else {
                sets.push_back(s);
              }
            }
            const scenarios::Scenario base = scenarios::load_default_scenario(sets);
            const auto results = cosim::validate(cosim::canonical_manoeuvres(base));
            std::vector<cosim::SpeedSweep> sweeps;
            std::vector<cosim::StaticPowerComparison> statics;
            const std::vector<std::string> vehicles = vehicle.empty() || vehicle == "auto"
                                                          ? cosim::sweep_vehicles(base)
                                                          : std::vector<std::string>{vehicle};
            for (const std::string& v : vehicles) {
              const scenarios::Scenario s = cosim::sweep_scenario(base, v);
              sweeps.push_back(cosim::speed_sweep(s));
              // Table I fits exist for the paper's two vehicles only.
              if (v == "mn505s" || v == "at4130") {
                statics.push_back(cosim::static_power_comparison(
                    s, {2.0, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0}));
              }
            }
            const std::filesystem::path file = std::filesystem::path(o->out_dir) / "validation.h5";
            cosim::write_validation_log(file, results, sweeps, statics);
            std::cout << cosim::validation_table(results);
            for (const auto& s : sweeps) std::cout << "\n" << cosim::speed_sweep_table(s);
            for (const auto& c : statics) std::cout << "\n" << cosim::static_power_table(c);
            const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - t0;
            std::cout << "log: " << file.string() << " (" << wall.count() << " s wall time)\n";
            return 0;
          }};
}

}  // namespace skyrelay::app
