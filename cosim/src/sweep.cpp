// The sweep engine: one instance, the run of a sweep or a shard around the worker pool
// (journal, progress, checkpoints), progress on stderr. Sweep files: sweep_spec.cpp;
// sweep.h5: sweep_h5.cpp; the folder, merge and status: sweep_dir.cpp.

#include "skyrelay/cosim/sweep.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <thread>

#include "skyrelay/cosim/run.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "sweep_files.hpp"
#include "sweep_journal.hpp"
#include "worker_pool.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

const char* to_string(InstanceStatus s) {
  switch (s) {
    case InstanceStatus::ok:
      return "ok";
    case InstanceStatus::plan_error:
      return "plan_error";
    case InstanceStatus::scenario_error:
      return "scenario_error";
    case InstanceStatus::failed:
      return "failed";
  }
  return "?";
}
// =======================================================================================
// One instance.

InstanceResult run_instance(const SweepSpec& spec, std::size_t grid_index, int mc_index,
                            int planner_threads) {
  InstanceResult r;
  r.grid_index = static_cast<std::int32_t>(grid_index);
  r.mc_index = mc_index;
  r.seed = instance_seed(spec, mc_index);
  const auto t0 = Clock::now();
  try {
    scenarios::Scenario s;
    try {
      s = instance_scenario(spec, grid_index, mc_index);
    } catch (const scenarios::ScenarioError& e) {
      r.status = InstanceStatus::scenario_error;
      r.reason = e.what();
      r.wall_time_s = seconds_since(t0);
      return r;
    }
    if (spec.record_layout) {
      for (const auto& p : s.ground_nodes.positions_m) {
        r.gn_position_m.push_back(p.x());
        r.gn_position_m.push_back(p.y());
      }
    }
    planner::Plan plan;
    if (spec.fly) {
      RunRecord rec = run(s, {}, {}, planner_threads);
      r.flown_r_min_bits = rec.flown_r_min_bits;
      r.flown_energy_j = rec.flown_energy_j;
      plan = std::move(rec.plan);
    } else {
      planner::PlannerOptions options = scenarios::planner_options(s);
      options.threads = planner_threads;
      plan = planner::make_plan(scenarios::planner_problem(s), options);
    }
    r.r_min_bits = plan.summary.r_min_bits;
    r.slots = plan.summary.slots;
    r.energy_j = plan.summary.energy_j;
    if (spec.record_gn_bits) r.gn_bits.assign(plan.gn_bits.begin(), plan.gn_bits.end());
    if (spec.record_trajectory) {
      for (const auto& q : plan.position_m)
        r.trajectory_m.insert(r.trajectory_m.end(), {q.x(), q.y(), q.z()});
      r.served_gn.assign(plan.served_gn.begin(), plan.served_gn.end());
    }
  } catch (const planner::PlanError& e) {
    r.status = InstanceStatus::plan_error;
    r.reason = e.what();
  } catch (const scenarios::ScenarioError& e) {  // e.g. run()'s step/slot check
    r.status = InstanceStatus::scenario_error;
    r.reason = e.what();
  } catch (const std::exception& e) {
    r.status = InstanceStatus::failed;
    r.reason = e.what();
  } catch (...) {
    r.status = InstanceStatus::failed;
    r.reason = "unknown exception";
  }
  if (r.status != InstanceStatus::ok) {
    r.r_min_bits = 0.0;
    r.slots = 0;
    r.energy_j = 0.0;
    r.gn_bits.clear();
    r.trajectory_m.clear();
    r.served_gn.clear();
  }
  r.wall_time_s = seconds_since(t0);
  return r;
}

// =======================================================================================
// The pool.

SweepOutcome run_sweep(const SweepSpec& spec, const fs::path& out_dir,
                       const SweepOptions& options) {
  const auto t0 = Clock::now();
  const double started_unix = detail::unix_now_s();
  const SweepDir dir{out_dir};
  const Shard shard = options.shard;
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw SweepError("--shard: index " + std::to_string(shard.index) + " outside 0.." +
                     std::to_string(shard.count - 1));
  }
  if (options.planner_threads < 0) {
    throw SweepError("planner threads per instance must be >= 0 (0: every core), got " +
                     std::to_string(options.planner_threads));
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!ec && !shard.whole()) fs::create_directories(out_dir / "shards", ec);
  if (ec) throw SweepError(out_dir.string() + ": cannot create output folder: " + ec.message());
  write_sweep_dir_spec(spec, out_dir);

  SweepOutcome out;
  out.h5_path = shard.whole() ? dir.h5() : fs::path();
  out.journal_path = dir.journal(shard);
  const auto M = static_cast<std::size_t>(spec.monte_carlo);

  // Own journal (locked, appended), then every other journal of the folder, read only:
  // an instance another shard or an earlier layout of shards finished is not run again.
  std::vector<InstanceResult> own;
  detail::Journal journal(out.journal_path, spec.hash(), spec.name, own, &out.skipped);
  Collected c;
  detail::collect_other_journals(spec, out_dir, out.journal_path, own, c);
  out.skipped.insert(out.skipped.end(), c.skipped.begin(), c.skipped.end());
  std::vector<InstanceResult>& results = c.results;
  std::vector<char>& done = c.done;

  // A re-run whose journals hold less than sweep.h5 (a journal removed or damaged) would
  // checkpoint a less complete sweep.h5 over it: refused before any work.
  if (shard.whole()) {
    detail::refuse_losing_instances(out.h5_path, spec,
                                    std::vector<std::int32_t>(done.begin(), done.end()));
  }
  const std::vector<std::size_t> share = shard_instances(spec, shard);
  out.total = share.size();
  std::vector<std::size_t> pending;
  std::size_t failed = 0;
  for (const std::size_t i : share) {
    if (!done[i]) {
      pending.push_back(i);
    } else {
      ++out.resumed;
      failed += results[i].status != InstanceStatus::ok;
    }
  }

  std::size_t jobs = options.jobs > 0 ? static_cast<std::size_t>(options.jobs)
                                      : std::max(1u, std::thread::hardware_concurrency());
  jobs = std::max<std::size_t>(1, std::min(jobs, pending.size()));

  // Results, the journal and the counters are shared by the workers and the ticks.
  std::mutex mu;
  std::size_t run_count = 0;
  std::atomic<long> started{0};

  char host[256] = "?";
  (void)::gethostname(host, sizeof host - 1);
  const auto write_progress = [&](bool finished) {
    detail::ProgressRecord p;
    p.shard = shard;
    p.started_unix_s = started_unix;
    p.updated_unix_s = detail::unix_now_s();
    {
      std::lock_guard lock(mu);
      p.done = out.resumed + run_count;
      p.run = run_count;
    }
    p.total = out.total;
    p.resumed = out.resumed;
    p.jobs = static_cast<int>(jobs);
    p.finished = finished;
    p.host = host;
    p.pid = static_cast<long>(::getpid());
    detail::write_text_atomic(dir.progress(shard), detail::encode_progress(p));
  };
  const auto report = [&](bool final_call) {
    if (!options.progress) return;
    SweepProgress p;
    {
      std::lock_guard lock(mu);
      p.done = out.resumed + run_count;
      p.failed = failed;
      p.rate_per_s = static_cast<double>(run_count);
    }
    p.total = out.total;
    p.resumed = out.resumed;
    p.elapsed_s = seconds_since(t0);
    p.rate_per_s = p.elapsed_s > 0.0 ? p.rate_per_s / p.elapsed_s : 0.0;
    p.eta_s = p.rate_per_s > 0.0 ? static_cast<double>(out.total - p.done) / p.rate_per_s : kNaN;
    p.final = final_call;
    options.progress(p);
  };
  write_progress(pending.empty());

  // The policy around the pool: journal every result as it finishes, report progress each
  // tick, rewrite the progress file and (one machine only) checkpoint sweep.h5 now and then.
  detail::PoolHooks hooks;
  hooks.item = [&](std::size_t j) {
    const std::size_t i = pending[j];
    InstanceResult r = run_instance(spec, i / M, static_cast<int>(i % M), options.planner_threads);
    std::lock_guard lock(mu);
    journal.append(r);
    failed += r.status != InstanceStatus::ok;
    results[i] = std::move(r);
    done[i] = 1;
    ++run_count;
  };
  hooks.stop = [&] {
    return (options.cancel != nullptr && options.cancel->load()) ||
           (options.max_new_instances >= 0 && started.fetch_add(1) >= options.max_new_instances);
  };
  auto last_checkpoint = Clock::now();
  auto last_progress_file = Clock::now();
  hooks.tick = [&] {
    report(false);
    if (seconds_since(last_progress_file) >= options.progress_file_interval_s) {
      write_progress(false);
      last_progress_file = Clock::now();
    }
    if (shard.whole() && seconds_since(last_checkpoint) >= options.checkpoint_interval_s) {
      SweepAggregate snapshot;
      {
        std::lock_guard lock(mu);  // aggregate under the lock, write outside it
        snapshot = aggregate_sweep(spec, results, done);
      }
      write_sweep_h5(out.h5_path, spec, snapshot);
      last_checkpoint = Clock::now();
    }
  };
  hooks.tick_s = options.progress_interval_s;
  detail::run_pool(pending.size(), jobs, hooks);

  if (shard.whole()) write_sweep_h5(out.h5_path, spec, results, done);
  out.run = run_count;
  out.failed = failed;
  out.complete = out.resumed + run_count == out.total;
  out.wall_time_s = seconds_since(t0);
  write_progress(out.complete);
  report(true);
  return out;
}

// =======================================================================================
// Progress on stderr.

std::function<void(const SweepProgress&)> stderr_progress(bool terminal, double line_interval_s) {
  auto last = std::make_shared<Clock::time_point>(Clock::now());
  auto printed_any = std::make_shared<bool>(false);
  return [terminal, line_interval_s, last, printed_any](const SweepProgress& p) {
    const auto fmt_time = [](double s) {
      if (!std::isfinite(s)) return std::string("?");
      const long t = std::lround(s);
      char buf[32];
      if (t >= 3600) {
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
      } else {
        std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
      }
      return std::string(buf);
    };
    const double frac =
        p.total > 0 ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
    char line[256];
    if (terminal) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(frac * kWidth);
      std::string bar(static_cast<std::size_t>(filled), '#');
      bar.resize(kWidth, '.');
      std::snprintf(line, sizeof line, "\r[%s] %zu/%zu %5.1f%%  %.1f/s  ETA %s  failed %zu\033[K",
                    bar.c_str(), p.done, p.total, 100.0 * frac, p.rate_per_s,
                    fmt_time(p.eta_s).c_str(), p.failed);
      std::fputs(line, stderr);
      if (p.final) std::fputs("\n", stderr);
      std::fflush(stderr);
      return;
    }
    if (!p.final && *printed_any &&
        std::chrono::duration<double>(Clock::now() - *last).count() < line_interval_s) {
      return;
    }
    *last = Clock::now();
    *printed_any = true;
    std::snprintf(line, sizeof line,
                  "skyrelay sweep: %zu/%zu (%.1f%%), %.1f instances/s, ETA %s, failed %zu%s\n",
                  p.done, p.total, 100.0 * frac, p.rate_per_s, fmt_time(p.eta_s).c_str(), p.failed,
                  p.final ? " (done)" : "");
    std::fputs(line, stderr);
    std::fflush(stderr);
  };
}

}  // namespace skyrelay::cosim
