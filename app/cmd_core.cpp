// skyrelay run | scenario show | info

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>

#include "commands.hpp"
#include "render_job.hpp"
#include "skyrelay/common/isolate.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/log_layout.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::app {
namespace {

namespace sc = skyrelay::scenarios;

sc::Scenario load(const std::string& file, const std::vector<std::string>& sets) {
  return file.empty() ? sc::load_default_scenario(sets) : sc::load_scenario_file(file, sets);
}

/// Progress of a long run on stderr: nothing for work under 3 s (most runs), then a line
/// every 5 s (a terminal: one line redrawn twice a second). finish() ends a redrawn line.
class RunProgress {
 public:
  explicit RunProgress(bool terminal) : terminal_(terminal), start_(Clock::now()), last_(start_) {}

  ProgressReport report() {
    return [this](const Progress& p) { print(p); };
  }
  void finish() {
    if (terminal_ && printed_) std::fputs("\n", stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  void print(const Progress& p) {
    const auto now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (elapsed < 3.0 || (printed_ && since < (terminal_ ? 0.5 : 5.0))) return;
    last_ = now;
    printed_ = true;
    std::string stage(p.stage);
    char line[256];
    if (p.total > 0) {
      std::snprintf(line, sizeof line, "skyrelay: %s: %.0f of %.0f %.*s (%.0f %%), %.0f s elapsed",
                    stage.c_str(), p.done, p.total, static_cast<int>(p.unit.size()), p.unit.data(),
                    100.0 * p.done / p.total, elapsed);
    } else {
      std::snprintf(line, sizeof line, "skyrelay: %s: %.0f %.*s so far, %.0f s elapsed",
                    stage.c_str(), p.done, static_cast<int>(p.unit.size()), p.unit.data(), elapsed);
    }
    std::fputs(terminal_ ? "\r" : "", stderr);
    std::fputs(line, stderr);
    std::fputs(terminal_ ? "\033[K" : "\n", stderr);
    std::fflush(stderr);
  }

  bool terminal_;
  Clock::time_point start_, last_;
  bool printed_ = false;
};

}  // namespace

void add_set_option(CLI::App* sub, std::vector<std::string>& sets) {
  sub->add_option("--set", sets,
                  "Override a key: dotted.key=value (value parsed as YAML); repeatable")
      ->type_name("KEY=VALUE");
}

void refuse_log_that_faults_the_reader(const std::string& file, const std::function<void()>& read) {
  // A sound read of even a long flight's log takes a few seconds; a library loop never ends.
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(file, ec);
  const std::chrono::milliseconds timeout{30'000 + (ec ? 0 : bytes / 20'000)};
  IsolatedOutcome probe;
  try {
    probe = run_isolated(
        [&] {
          try {
            read();
          } catch (...) {
            // a refused file: the parent meets it again; the library's close still runs
          }
          // What the library does at exit: some files make it crash only there.
          cosim::h5_close_library();
        },
        timeout);
  } catch (const std::system_error&) {
    return;  // no child process here (a process limit): read unguarded, as before the check
  }
  if (probe.status == IsolatedStatus::completed) return;
  throw BadInput(file + ": not a log skyrelay can read: the HDF5 library " +
                 (probe.status == IsolatedStatus::crashed ? "crashed reading it ("
                                                          : "did not finish reading it (") +
                 probe.description + "); the file is malformed");
}

const CLI::Validator& non_empty_folder() {
  static const CLI::Validator v(
      [](std::string& s) {
        return s.empty() ? std::string("expected an output folder, got an empty path")
                         : std::string();
      },
      "DIR");
  return v;
}

Command add_run_command(CLI::App& app) {
  struct Opts {
    std::string file, out_dir = "out";
    std::vector<std::string> sets;
    bool json = false, quiet = false;
    int threads = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "run", "Plan, fly and log a scenario (the embedded default if no FILE); writes OUT/run.h5");
  sub->add_option("FILE", o->file, "Scenario YAML file (keys absent from it keep their defaults)")
      ->check(CLI::ExistingFile);
  add_set_option(sub, o->sets);
  sub->add_option("--out", o->out_dir, "Output folder for run.h5")
      ->capture_default_str()
      ->check(non_empty_folder());
  sub->add_flag("--json", o->json, "Print the summary as one JSON object on stdout");
  sub->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
  sub->add_option("--threads", o->threads,
                  "Planner threads for the search over the slot count N (0: all cores); the "
                  "plan is the same for any count")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  return {
      sub, [o] {
        const sc::Scenario scenario = load(o->file, o->sets);  // validated before any work
        const std::filesystem::path log_path = std::filesystem::path(o->out_dir) / "run.h5";
        if (!o->quiet && !o->json) {
          std::cerr << "skyrelay: running "
                    << (o->file.empty() ? "the embedded default scenario" : o->file) << " -> "
                    << log_path.string() << "\n";
        }
        // Long work (a big battery, a fine step) shows progress; the work is bounded at load.
        RunProgress progress(::isatty(STDERR_FILENO) == 1);
        const cosim::RunRecord record = cosim::run(
            scenario, {}, o->quiet || o->json ? ProgressReport{} : progress.report(), o->threads);
        progress.finish();
        cosim::write_run_log(log_path, record);
        if (o->json) {
          std::cout << cosim::summary_json(record, log_path) << "\n";
        } else if (!o->quiet) {
          std::cout << cosim::summary_text(record) << "log              " << log_path.string()
                    << "\n";
        }
        // The log is the run's product; a build without rendering says so and still succeeds.
        if (scenario.render.enabled && !render_available()) {
          std::cerr << "skyrelay: note: render.enabled is set but this build cannot render "
                       "(no OSMesa/FreeType/libpng); the run log is written, no video\n";
        } else if (scenario.render.enabled) {
          const auto& r = scenario.render;
          RenderJob job{
              log_path, o->out_dir, r.camera, r.width_px, r.height_px,        r.fps, r.speed, {},
              {},       r.video,    {},       4,          o->quiet || o->json};
          if (const int rc = run_render_job(job, std::cerr); rc != 0) return rc;
        }
        // A crashed flight is a result, logged and rendered, with its own exit code (3).
        if (const int rc = cosim::exit_code(record); rc != 0) {
          if (!o->quiet) {
            std::cerr << "skyrelay: the flight crashed (" << physics::to_string(record.crash_cause)
                      << " at " << record.outcome_time_s << " s)\n";
          }
          return rc;
        }
        return 0;
      }};
}

Command add_scenario_command(CLI::App& app) {
  struct Opts {
    std::string file;
    std::vector<std::string> sets;
    bool diff = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("scenario", "Inspect scenario files");
  sub->require_subcommand(1);
  CLI::App* show = sub->add_subcommand(
      "show",
      "Print the fully resolved scenario (every key, with defaults and GN positions); keys the "
      "file or --set gave are marked with where they came from");
  show->add_option("FILE", o->file, "Scenario YAML file (default: the embedded default scenario)")
      ->check(CLI::ExistingFile);
  add_set_option(show, o->sets);
  show->add_flag("--diff", o->diff,
                 "Print only the keys the file and --set gave (what differs from the defaults "
                 "every file inherits)");
  return {sub, [o] {
            sc::KeyOrigins origins;
            const sc::Scenario s =
                o->file.empty() ? sc::load_scenario(sc::default_scenario_yaml(),
                                                    "default.yaml (embedded)", o->sets, &origins)
                                : sc::load_scenario_file(o->file, o->sets, &origins);
            std::cout << sc::to_yaml(s, origins, o->diff);
            return 0;
          }};
}

Command add_info_command(CLI::App& app) {
  struct Opts {
    std::string file;
    bool json = false, layout = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("info", "Print a summary of a run log, or the log layout");
  CLI::Option* file =
      sub->add_option("RUN_H5", o->file, "HDF5 log written by skyrelay")->check(CLI::ExistingFile);
  sub->add_flag("--json", o->json,
                "Print the summary as one JSON object: attributes by layout key, datasets with "
                "shape, units and description");
  sub->add_flag("--layout", o->layout,
                "Print the run log's layout (every entry's path, type, shape, units, "
                "description) as JSON, and no file is read")
      ->excludes(file);
  sub->callback([sub, o] {
    if (!o->layout && o->file.empty()) {
      throw CLI::RequiredError(sub->get_name() + ": RUN_H5 (or --layout)");
    }
  });
  return {sub,
          [o] {
            if (o->layout) {
              std::cout << cosim::run_log::layout_json();
              return 0;
            }
            const auto describe = [o] {
              return o->json ? cosim::describe_log_json(o->file) + "\n"
                             : cosim::describe_log(o->file);
            };
            refuse_log_that_faults_the_reader(o->file, [&] { (void)describe(); });
            try {
              std::cout << describe();
            } catch (const cosim::H5Error& e) {
              throw BadInput(e.what());  // the file named is not a readable log
            }
            return 0;
          },
          true};
}

}  // namespace skyrelay::app
