// skyrelay sweep SWEEP.yaml --out DIR [--jobs N] [--mc M] [--fly]

#include <pthread.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "skyrelay/cosim/sweep.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::app {
namespace {

constexpr int kExitInterrupted = 130;  // the shell's convention for SIGINT

/// Turns Ctrl-C into a cancellation flag for its lifetime. A signal handler would not do:
/// CBC (the MILP schedule) installs its own SIGINT handler while it solves and so would
/// swallow ours. Instead SIGINT is blocked in this thread and every thread started from
/// it (the workers, CBC's), and a watcher thread takes it with sigtimedwait, whatever
/// handler is installed. The first Ctrl-C stops new instances (those in flight finish
/// and sweep.h5 is written); a second one exits at once, losing only the instances in
/// flight (the journal holds every finished one).
class SigintWatch {
 public:
  SigintWatch() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    pthread_sigmask(SIG_BLOCK, &set, &saved_mask_);
    watcher_ = std::thread([this, set] {
      const timespec tick{0, 200'000'000};
      while (!done_.load()) {
        if (sigtimedwait(&set, nullptr, &tick) != SIGINT) continue;
        if (interrupted_.exchange(true)) std::_Exit(kExitInterrupted);
        static const char msg[] =
            "\nskyrelay: interrupted: finishing the instances in flight (Ctrl-C again to "
            "abort)\n";
        (void)!::write(STDERR_FILENO, msg, sizeof msg - 1);
      }
    });
  }
  ~SigintWatch() {
    done_ = true;
    watcher_.join();
    pthread_sigmask(SIG_SETMASK, &saved_mask_, nullptr);
  }
  SigintWatch(const SigintWatch&) = delete;
  SigintWatch& operator=(const SigintWatch&) = delete;

  const std::atomic<bool>* flag() const { return &interrupted_; }
  bool interrupted() const { return interrupted_.load(); }

 private:
  std::atomic<bool> interrupted_{false}, done_{false};
  sigset_t saved_mask_{};
  std::thread watcher_;
};

}  // namespace

Command add_sweep_command(CLI::App& app) {
  struct Opts {
    std::string file, out_dir;
    int jobs = 0, mc = 0;
    long limit = -1;
    bool fly = false, quiet = false;
    std::vector<std::string> sets;
    long show_instance = -1;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "Run a Monte Carlo parameter sweep (grid x Monte Carlo layouts) into DIR/sweep.h5; "
      "rerunning the same command resumes it");
  sub->add_option("SWEEP", o->file, "Sweep YAML file (see scenarios/paper/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out", o->out_dir, "Output folder (sweep.h5, journal.txt)")->required();
  sub->add_option("--jobs,-j", o->jobs, "Worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--mc", o->mc, "Monte Carlo count M (default: the file's monte_carlo)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--fly", o->fly,
                "Fly every instance (cosim::run) and record flown r_min and energy error");
  add_set_option(sub, o->sets);
  sub->add_option("--limit", o->limit,
                  "Stop after this many newly run instances (resume later); for testing")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--show-instance", o->show_instance,
                  "Print the resolved scenario of instance I (= g * M + m) and exit")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("-q,--quiet", o->quiet, "No progress and no summary");
  return {sub, [o] {
            cosim::SweepSpec spec;
            try {
              spec = cosim::load_sweep_file(o->file);
              if (!o->sets.empty()) cosim::add_overrides(spec, o->sets);
            } catch (const cosim::SweepError& e) {
              // Bad input, not a failure while running: main maps this to exit code 2.
              throw scenarios::ScenarioError(e.what());
            }
            if (o->mc > 0) spec.monte_carlo = o->mc;
            if (o->fly) spec.fly = true;
            if (o->show_instance >= 0) {
              const auto i = static_cast<std::size_t>(o->show_instance);
              if (i >= spec.instances()) {
                throw cosim::SweepError("--show-instance: " + std::to_string(i) +
                                        " is past the last instance " +
                                        std::to_string(spec.instances() - 1));
              }
              const auto m = static_cast<std::size_t>(spec.monte_carlo);
              std::cout << scenarios::to_yaml(
                  cosim::instance_scenario(spec, i / m, static_cast<int>(i % m)));
              return 0;
            }
            cosim::SweepOptions opt;
            opt.jobs = o->jobs;
            opt.max_new_instances = o->limit;
            if (!o->quiet) opt.progress = cosim::stderr_progress(::isatty(STDERR_FILENO) == 1);
            if (!o->quiet) {
              std::cerr << "skyrelay: sweep " << spec.name << ": " << spec.grid_points()
                        << " grid points x " << spec.monte_carlo
                        << " Monte Carlo = " << spec.instances() << " instances"
                        << (spec.fly ? ", flown" : "") << " -> " << o->out_dir << "/sweep.h5\n";
            }
            cosim::SweepOutcome r;
            bool interrupted = false;
            {
              SigintWatch watch;
              opt.cancel = watch.flag();
              r = cosim::run_sweep(spec, o->out_dir, opt);
              interrupted = watch.interrupted();
            }
            if (!o->quiet) {
              std::cout << "instances        " << r.total << " (" << r.resumed
                        << " from the journal, " << r.run << " run now, " << r.failed
                        << " failed)\n"
                        << "wall time        " << r.wall_time_s << " s";
              if (r.run > 0 && r.wall_time_s > 0.0) {
                std::cout << " (" << static_cast<double>(r.run) / r.wall_time_s << " instances/s)";
              }
              std::cout << "\nresults          " << r.h5_path.string()
                        << (r.complete ? "" : " (partial)") << "\n";
            }
            if (!r.complete) {
              std::cerr << "skyrelay: sweep stopped with " << r.resumed + r.run << " of " << r.total
                        << " instances done; rerun the same command to resume\n";
              return interrupted ? kExitInterrupted : 0;
            }
            return 0;
          }};
}

}  // namespace skyrelay::app
