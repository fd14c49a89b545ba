// skyrelay: plan, fly and log UAV-mounted RIS / full-duplex relay missions.
// Exit codes: 0 success, 2 bad usage or bad input, 1 failure while running, 3 the simulated
// flight crashed (logged like any run).

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

#include "commands.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace {
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;
// Runs the parsed command; its errors become exit codes.
int run_parsed(const std::vector<skyrelay::app::Command>& commands) {
  namespace app = skyrelay::app;
  try {
    for (const app::Command& c : commands) {
      if (c.sub->parsed()) return c.run();
    }
  } catch (const skyrelay::scenarios::ScenarioError& e) {
    std::cerr << "skyrelay: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const app::BadInput& e) {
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
}  // namespace

int main(int argc, char** argv) {
  // A closed pipe (ffmpeg exiting early, `skyrelay ... | head`) must be an EPIPE error that
  // the code reports, not a silent death by SIGPIPE. Process-wide, so it is set here.
  std::signal(SIGPIPE, SIG_IGN);
  namespace app = skyrelay::app;
  CLI::App cli{
      "skyrelay: co-simulation of flight physics and radio link for UAV-mounted relays.\n"
      "Plans a UAV-mounted RIS or full-duplex relay mission between ground nodes and a\n"
      "base station, flies it, evaluates the link at every step and logs it as HDF5."};
  cli.set_version_flag("--version", std::string("skyrelay ") + skyrelay::cosim::version());
  cli.require_subcommand(1);
  const std::vector<app::Command> commands{
      app::add_run_command(cli),          app::add_scenario_command(cli),
      app::add_info_command(cli),         app::add_sweep_command(cli),
      app::add_render_command(cli),       app::add_validate_command(cli),
      app::add_propeller_command(cli),    app::add_vehicle_command(cli),
      app::add_thrust_stand_command(cli),
  };

  // CLI11 reports a mistyped command only as "A subcommand is required": name it.
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string names;
    bool known = false;
    for (const app::Command& c : commands) {
      known = known || c.sub->get_name() == word;
      names += (names.empty() ? "" : ", ") + c.sub->get_name();
    }
    if (!known) {
      std::cerr << "skyrelay: error: unknown command '" << word << "'; expected one of " << names
                << "\n";
      return kExitBadInput;
    }
  }
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? 0 : kExitBadInput;
  }
  const int code = run_parsed(commands);
  // info and render (Command::reads_user_log) read a log the user names with libhdf5, which on some
  // malformed files writes past its buffers without crashing (its global heap, H5HG_read). The
  // child process that reads the log first sees nothing then, but freeing the command line's state
  // at exit aborted (free(): invalid pointer; found by fuzzing, tests/app/data/hdf5_faults). By now
  // these commands have written and closed all they write, so they end without freeing: the
  // operating system takes the memory back and the exit code stands.
  for (const app::Command& c : commands) {
    if (c.sub->parsed() && c.reads_user_log) {
      std::cout.flush();
      std::cerr.flush();
      std::fflush(nullptr);
#if defined(__SANITIZE_ADDRESS__)
      __lsan_do_leak_check();  // what exit would have run
#endif
      std::_Exit(code);
    }
  }
  return code;
}
