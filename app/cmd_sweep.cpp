// skyrelay sweep SWEEP.yaml --out DIR [--jobs N] [--threads T] [--mc M] [--fly] [--shard I/N]
//   [--slurm ...]
// skyrelay sweep merge DIR | skyrelay sweep status DIR

#include <pthread.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.hpp"
#include "skyrelay/common/json_text.hpp"
#include "skyrelay/cosim/sweep.hpp"
#include "skyrelay/cosim/sweep_slurm.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::app {
namespace {

constexpr int kExitInterrupted = 130;  // the shell's convention for SIGINT

/// Turns Ctrl-C into a cancellation flag for its lifetime. A signal handler would not do:
/// a library may install its own SIGINT handler and swallow ours (CBC's command-line driver
/// did). Instead SIGINT is blocked in this thread and every thread started from it (the
/// workers, the planner's), and a watcher thread takes it with sigtimedwait, whatever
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

/// Bad input, not a failure while running: main maps ScenarioError to exit code 2.
template <typename F>
auto as_bad_input(F&& f) {
  try {
    return f();
  } catch (const cosim::SweepError& e) {
    throw scenarios::ScenarioError(e.what());
  }
}

double finite_or(double v, double fallback) {
  return std::isfinite(v) ? v : fallback;
}

std::string hms(double s) {
  if (!std::isfinite(s)) return "?";
  const long t = std::lround(s);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

std::filesystem::path self_exe() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path("skyrelay") : p;
}

int run_merge(const std::string& dir, bool json) {
  const cosim::SweepSpec spec = as_bad_input([&] { return cosim::load_sweep_dir_spec(dir); });
  // A folder that cannot be merged without losing results is bad input (exit 2, sweep.h5
  // kept); a failed write stays a failure while running (H5Error, exit 1).
  const cosim::MergeOutcome m = as_bad_input([&] { return cosim::merge_sweep(spec, dir); });
  for (const auto& w : m.skipped) std::cerr << "skyrelay: warning: " << w << "\n";
  const int shards = cosim::sweep_shard_layout(dir);
  if (json) {
    nlohmann::json j{
        {"sweep", spec.name},           {"instances", m.total},   {"done", m.done},
        {"missing", m.missing.size()},  {"complete", m.complete}, {"journals", m.journals},
        {"results", m.h5_path.string()}};
    j["missing_instances"] = m.missing;
    std::cout << json_text(j) << "\n";
  } else {
    std::cout << "merged           " << m.done << " of " << m.total << " instances from "
              << m.journals << " journal" << (m.journals == 1 ? "" : "s") << "\n"
              << "results          " << m.h5_path.string() << (m.complete ? "" : " (partial)")
              << "\n";
  }
  if (!m.complete) {
    std::cerr << "skyrelay: sweep merge: " << m.missing.size() << " of " << m.total
              << " instances missing: " << cosim::describe_missing(spec, m.missing, shards) << "\n";
    return 1;
  }
  return 0;
}

int run_status(const std::string& dir, int shards, bool json) {
  const cosim::SweepStatus st = as_bad_input([&] { return cosim::sweep_status(dir, shards); });
  if (json) {
    nlohmann::json j{{"sweep", st.name},
                     {"hash", st.hash},
                     {"instances", st.total},
                     {"done", st.done},
                     {"failed", st.failed},
                     {"shard_count", st.shard_count},
                     {"mean_instance_s", number_or_null<nlohmann::json>(st.mean_instance_s)},
                     {"remaining_core_s", number_or_null<nlohmann::json>(st.remaining_core_s)},
                     {"eta_s", number_or_null<nlohmann::json>(st.eta_s)},
                     {"merged", st.h5_complete}};
    j["shards"] = nlohmann::json::array();
    for (const auto& s : st.shards) {
      j["shards"].push_back({{"shard", cosim::to_string(s.shard)},
                             {"done", s.done},
                             {"total", s.total},
                             {"started", s.started},
                             {"running", s.running},
                             {"rate_per_s", s.rate_per_s},
                             {"eta_s", number_or_null<nlohmann::json>(s.eta_s)},
                             {"since_update_s", number_or_null<nlohmann::json>(s.since_update_s)},
                             {"host", s.host}});
    }
    j["warnings"] = st.warnings;
    std::cout << json_text(j) << "\n";
    return 0;
  }
  for (const auto& w : st.warnings) std::cerr << "skyrelay: warning: " << w << "\n";
  char pct[32];
  std::snprintf(
      pct, sizeof pct, "%.1f",
      st.total ? 100.0 * static_cast<double>(st.done) / static_cast<double>(st.total) : 100.0);
  std::cout << "sweep            " << st.name << " (" << st.hash << ")\n"
            << "instances        " << st.done << " of " << st.total << " done (" << pct << " %), "
            << st.failed << " failed\n";
  if (st.shard_count > 1 || !st.shards.empty()) {
    std::cout << "shard            done/total   state\n";
    for (const auto& s : st.shards) {
      char line[160];
      const char* state = s.done == s.total ? "finished"
                          : s.running       ? "running"
                          : s.started       ? "stopped"
                                            : "not started";
      std::snprintf(line, sizeof line, "%-16s %6zu/%-6zu %s", cosim::to_string(s.shard).c_str(),
                    s.done, s.total, state);
      std::cout << line;
      if (s.running) {
        char rate[64];
        std::snprintf(rate, sizeof rate, "  %.3g instances/s, ETA ", s.rate_per_s);
        std::cout << rate << hms(s.eta_s) << " on " << s.host;
      }
      std::cout << "\n";
    }
  }
  char cost[96];
  std::snprintf(cost, sizeof cost, "%.3g s (mean wall time)\nremaining        %.3g core-hours",
                finite_or(st.mean_instance_s, 0.0), finite_or(st.remaining_core_s / 3600.0, 0.0));
  std::cout << "per instance     " << cost << "\n"
            << "ETA              " << (st.done == st.total ? std::string("done") : hms(st.eta_s))
            << (std::isfinite(st.eta_s) || st.done == st.total ? "" : " (nothing running)") << "\n"
            << "sweep.h5         "
            << (st.h5_complete ? "complete" : "not merged yet (skyrelay sweep merge DIR)") << "\n";
  return 0;
}

}  // namespace

Command add_sweep_command(CLI::App& app) {
  struct Opts {
    std::string file, out_dir, shard;
    int jobs = 0;
    int threads = 1;
    long mc = 0;
    long limit = -1;
    bool fly = false, quiet = false, json = false;
    std::vector<std::string> sets;
    long show_instance = -1;
    bool slurm = false;
    cosim::SlurmOptions slurm_opt;
    std::string merge_dir, status_dir;
    int status_shards = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "Run a Monte Carlo parameter sweep (grid x Monte Carlo layouts) into DIR/sweep.h5; "
      "rerunning the same command resumes it. `sweep merge DIR` joins shards, `sweep status "
      "DIR` shows progress");
  sub->add_option("SWEEP", o->file, "Sweep YAML file (see scenarios/paper/*.yaml)")
      ->check(CLI::ExistingFile);
  sub->add_option("--out", o->out_dir, "Output folder (sweep.h5, journals)")
      ->check(non_empty_folder());
  sub->add_option("--jobs,-j", o->jobs, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 4096));
  sub->add_option("--threads", o->threads,
                  "Planner threads per instance (0: all cores); jobs x threads run at once, so "
                  "more than 1 only helps sweeps of fewer instances than cores")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  sub->add_option("--mc", o->mc, "Monte Carlo count M (default: the file's monte_carlo)");
  sub->add_flag("--fly", o->fly,
                "Fly every instance (cosim::run) and record flown r_min and energy error");
  add_set_option(sub, o->sets);
  sub->add_option("--shard", o->shard,
                  "Run only shard I of N (0 <= I < N), interleaved; writes DIR/shards/, no "
                  "sweep.h5: join with `sweep merge DIR`");
  sub->add_option("--limit", o->limit,
                  "Stop after this many newly run instances (resume later); for testing")
      ->check(CLI::Range(0L, 1'000'000'000L));
  sub->add_option("--show-instance", o->show_instance,
                  "Print the resolved scenario of instance I (= g * M + m) and exit")
      ->check(CLI::Range(0L, 1'000'000'000L));
  sub->add_flag("-q,--quiet", o->quiet, "No progress and no summary");
  sub->add_flag("--json", o->json, "Print the summary as one JSON object on stdout");
  CLI::Option* slurm = sub->add_flag(
      "--slurm", o->slurm,
      "Submit the sweep to Slurm as a job array of shards plus a merge job; rerun to resubmit "
      "only unfinished shards");
  sub->add_option("--tasks", o->slurm_opt.tasks,
                  "Slurm: array tasks = shards (default: the last submission's, else "
                  "min(instances, 100)); capped at MaxArraySize")
      ->needs(slurm);
  sub->add_option("--cpus-per-task", o->slurm_opt.cpus_per_task,
                  "Slurm: CPUs (worker threads) per task (default 1)")
      ->needs(slurm);
  sub->add_option("--time", o->slurm_opt.time, "Slurm: time limit per task, [D-]HH:MM:SS")
      ->needs(slurm);
  sub->add_option("--partition", o->slurm_opt.partition, "Slurm: partition")->needs(slurm);
  sub->add_option("--account", o->slurm_opt.account, "Slurm: account")->needs(slurm);
  sub->add_flag("--dry-run", o->slurm_opt.dry_run, "Slurm: write the job scripts, submit nothing")
      ->needs(slurm);

  CLI::App* merge = sub->add_subcommand(
      "merge", "Build DIR/sweep.h5 from every shard's journal (exit 1 if instances are missing)");
  merge->add_option("DIR", o->merge_dir, "Sweep output folder")->required();
  merge->add_flag("--json", o->json, "Print the summary as one JSON object on stdout");
  CLI::App* status = sub->add_subcommand("status", "Show done/total per shard and an ETA");
  status->add_option("DIR", o->status_dir, "Sweep output folder")->required();
  status
      ->add_option("--shards", o->status_shards,
                   "Shard layout N to show (default: the last Slurm submission's or shards')")
      ->check(CLI::Range(0, 100000));
  status->add_flag("--json", o->json, "Print the status as one JSON object on stdout");

  return {sub, [o, sub, merge, status] {
            if (merge->parsed()) return run_merge(o->merge_dir, o->json);
            if (status->parsed()) return run_status(o->status_dir, o->status_shards, o->json);
            if (o->file.empty() || o->out_dir.empty()) {
              throw scenarios::ScenarioError(
                  "sweep: expected SWEEP --out DIR (or `sweep merge DIR`, `sweep status DIR`); "
                  "see skyrelay sweep --help");
            }
            cosim::SweepSpec spec = as_bad_input([&] {
              cosim::SweepSpec s = cosim::load_sweep_file(o->file, o->sets);
              if (sub->count("--mc") > 0) cosim::set_monte_carlo(s, o->mc);
              return s;
            });
            if (o->fly) spec.fly = true;
            const cosim::Shard shard = as_bad_input([&] {
              return sub->count("--shard") == 0 ? cosim::Shard{} : cosim::parse_shard(o->shard);
            });
            if (!o->quiet && !o->json) {
              for (const auto& w : cosim::sweep_warnings(spec))
                std::cerr << "skyrelay: warning: " << w << "\n";
            }
            if (o->show_instance >= 0) {
              const auto i = static_cast<std::size_t>(o->show_instance);
              if (i >= spec.instances()) {
                throw scenarios::ScenarioError("--show-instance: " + std::to_string(i) +
                                               " is past the last instance " +
                                               std::to_string(spec.instances() - 1));
              }
              const auto m = static_cast<std::size_t>(spec.monte_carlo);
              std::cout << scenarios::to_yaml(
                  cosim::instance_scenario(spec, i / m, static_cast<int>(i % m)));
              return 0;
            }
            if (o->slurm) {
              if (sub->count("--shard") > 0) {
                throw scenarios::ScenarioError("--slurm and --shard: Slurm runs the shards");
              }
              cosim::SlurmOptions so = o->slurm_opt;
              so.skyrelay_exe = self_exe();
              so.sweep_file = o->file;
              const cosim::SlurmSubmission r =
                  as_bad_input([&] { return cosim::submit_slurm(spec, o->out_dir, so); });
              if (o->json) {
                nlohmann::json j{{"sweep", spec.name},
                                 {"instances", spec.instances()},
                                 {"tasks", r.tasks},
                                 {"max_array_size", r.max_array_size},
                                 {"unfinished_shards", r.unfinished},
                                 {"queued_shards", r.queued},
                                 {"submitted_shards", r.submitted},
                                 {"array_job_id", r.array_job_id},
                                 {"merge_job_id", r.merge_job_id},
                                 {"cancelled", r.cancelled},
                                 {"dry_run", so.dry_run},
                                 {"nothing_to_do", r.nothing_to_do},
                                 {"sweep_script", r.sweep_script.string()},
                                 {"merge_script", r.merge_script.string()},
                                 {"notes", r.notes}};
                std::cout << json_text(j) << "\n";
                return 0;
              }
              for (const auto& n : r.notes) std::cerr << "skyrelay: note: " << n << "\n";
              std::cout << "scripts          " << r.sweep_script.string() << "\n"
                        << "                 " << r.merge_script.string() << "\n"
                        << "shards           " << r.tasks << " (" << spec.instances()
                        << " instances; unfinished: " << r.unfinished.size();
              if (!r.queued.empty())
                std::cout << ", " << r.queued.size() << " still queued or running";
              std::cout << ")\n";
              if (so.dry_run) {
                std::cout << "dry run          would submit --array="
                          << (r.submitted.empty() ? std::string("(none)")
                                                  : cosim::slurm_array_list(r.submitted))
                          << " and the merge job\n";
              } else if (r.nothing_to_do) {
                std::cout << "nothing to do    every shard finished and sweep.h5 is complete\n";
              } else {
                if (!r.array_job_id.empty()) {
                  std::cout << "array job        " << r.array_job_id
                            << " (--array=" << cosim::slurm_array_list(r.submitted) << ")\n";
                }
                for (const auto& c : r.cancelled)
                  std::cout << "replaced merge   " << c << " (cancelled)\n";
                std::cout << "merge job        " << r.merge_job_id << " (afterok)\n";
              }
              return 0;
            }

            cosim::SweepOptions opt;
            opt.jobs = o->jobs;
            opt.planner_threads = o->threads;
            opt.shard = shard;
            opt.max_new_instances = o->limit;
            const bool chatty = !o->quiet && !o->json;
            if (chatty) opt.progress = cosim::stderr_progress(::isatty(STDERR_FILENO) == 1);
            const auto share = cosim::shard_instances(spec, shard).size();
            if (chatty) {
              std::cerr << "skyrelay: sweep " << spec.name << ": " << spec.grid_points()
                        << " grid points x " << spec.monte_carlo
                        << " Monte Carlo = " << spec.instances() << " instances"
                        << (spec.fly ? ", flown" : "");
              if (!shard.whole()) {
                std::cerr << "; shard " << cosim::to_string(shard) << ": " << share
                          << " instances -> " << o->out_dir << "/shards/\n";
              } else {
                std::cerr << " -> " << o->out_dir << "/sweep.h5\n";
              }
            }
            cosim::SweepOutcome r;
            bool interrupted = false;
            {
              SigintWatch watch;
              opt.cancel = watch.flag();
              r = cosim::run_sweep(spec, o->out_dir, opt);
              interrupted = watch.interrupted();
            }
            for (const auto& w : r.skipped) std::cerr << "skyrelay: warning: " << w << "\n";
            if (o->json) {
              nlohmann::json j{{"sweep", spec.name},
                               {"hash", spec.hash()},
                               {"shard", cosim::to_string(shard)},
                               {"instances", r.total},
                               {"sweep_instances", spec.instances()},
                               {"resumed", r.resumed},
                               {"run", r.run},
                               {"failed", r.failed},
                               {"complete", r.complete},
                               {"interrupted", interrupted},
                               {"wall_time_s", r.wall_time_s},
                               {"journal", r.journal_path.string()}};
              j["results"] =
                  r.h5_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.h5_path.string());
              std::cout << json_text(j) << "\n";
            } else if (!o->quiet) {
              std::cout << "instances        " << r.total << " (" << r.resumed << " from journals, "
                        << r.run << " run now, " << r.failed << " failed)\n"
                        << "wall time        " << r.wall_time_s << " s";
              if (r.run > 0 && r.wall_time_s > 0.0) {
                std::cout << " (" << static_cast<double>(r.run) / r.wall_time_s << " instances/s)";
              }
              if (r.h5_path.empty()) {
                std::cout << "\njournal          " << r.journal_path.string()
                          << " (join shards: skyrelay sweep merge " << o->out_dir << ")\n";
              } else {
                std::cout << "\nresults          " << r.h5_path.string()
                          << (r.complete ? "" : " (partial)") << "\n";
              }
            }
            if (!r.complete) {
              if (!o->quiet) {
                std::cerr << "skyrelay: sweep stopped with " << r.resumed + r.run << " of "
                          << r.total << " instances done; rerun the same command to resume\n";
              }
              return interrupted ? kExitInterrupted : 0;
            }
            return 0;
          }};
}

}  // namespace skyrelay::app
