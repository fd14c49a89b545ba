#pragma once
// Each subcommand lives in its own file and registers itself here; main() parses,
// runs the chosen one and maps exceptions to exit codes.

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace skyrelay::app {

struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;  ///< returns the exit code; throws on failure
  /// Reads a log the user names with libhdf5, which on some malformed files damages the heap
  /// without crashing: main() then ends the process without freeing (see there).
  bool reads_user_log = false;
};

Command add_run_command(CLI::App& app);
Command add_scenario_command(CLI::App& app);
Command add_info_command(CLI::App& app);
Command add_sweep_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_validate_command(CLI::App& app);
Command add_propeller_command(CLI::App& app);
Command add_vehicle_command(CLI::App& app);
Command add_thrust_stand_command(CLI::App& app);

/// Adds the repeatable `--set KEY=VALUE` option.
void add_set_option(CLI::App* sub, std::vector<std::string>& sets);

/// A file the user named that is not what the command reads (a log that is not a skyrelay
/// log): bad input, exit code 2, like a bad scenario.
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `read` of the log `file` once in a child process (common/isolate.hpp) before the
/// command reads it itself: a file that crashes or hangs the HDF5 library (libhdf5 1.10 has
/// such faults on malformed files) is refused as BadInput naming the file, instead of
/// killing skyrelay. Costs one more read of the file. Call it before any thread starts.
/// Where no child process can be started (a process limit), the file is read unguarded.
void refuse_log_that_faults_the_reader(const std::string& file, const std::function<void()>& read);

/// Refuses an empty --out: it would write into the current folder by accident.
const CLI::Validator& non_empty_folder();

}  // namespace skyrelay::app
