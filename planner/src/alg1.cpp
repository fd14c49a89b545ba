// Benchmark search over (N, size) and Algorithm 1 (alternating PA.2 and PQ.4 for
// every candidate N).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "detail.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/planner/sca.hpp"
#include "skyrelay/planner/trajectory.hpp"

namespace skyrelay::planner::detail {
namespace {

// [N_min, N_max] of Sec. II-C, guarded so that at least one slot count is tried.
void slot_range(const Problem& problem, int& n_lo, int& n_hi) {
  const PowerParams& pw = problem.power;
  const double relay_w =
      problem.link.payload == radio::Payload::fdr ? problem.link.fdr.relay_max_power_w : 0.0;
  n_hi = max_slots(pw, relay_w);
  if (n_hi < 2) {
    std::ostringstream msg;
    msg << "battery of " << pw.battery_j / 3600.0 << " Wh cannot power a flight of two "
        << pw.slot_s << " s slots (take-off and return): hovering needs "
        << slot_power_w(pw, 0.0, relay_w) << " W";
    throw PlanError(msg.str());
  }
  n_lo = std::clamp(min_slots(pw, relay_w), 2, n_hi);
}

void fill_sweep(Plan& plan, const std::map<int, double>& trace) {
  plan.n_sweep_slots.clear();
  plan.n_sweep_r_min_bits.clear();
  for (const auto& [n, r] : trace) {
    plan.n_sweep_slots.push_back(n);
    plan.n_sweep_r_min_bits.push_back(r);
  }
  plan.summary.candidates = static_cast<int>(trace.size());
}

struct Alg1Outcome {
  Plan plan;
  int outer = 0;
  std::string termination;
};

// An initial trajectory Q_init of step 3.
struct Candidate {
  std::string init;
  double size_m = 0.0;
  std::vector<Eigen::Vector3d> position_m;
};

// What Algorithm 1's initial trajectories need that is independent of N (computed once).
struct InitData {
  const Tour* tour = nullptr;
  const Eigen::Vector3d* hover_point = nullptr;  ///< max_min_hover_point
};

// Q_init of planner.init at this N, in the order hover, circle, rhombus, spiral, tour, hover
// point; those that do not fit N slots are left out (the tour is, when it cannot fly even at
// scale 0).
std::vector<Candidate> initial_trajectories(const Problem& problem, Init init, int slots,
                                            const InitData& data) {
  std::vector<Shape> shapes;
  bool with_tour = false, with_point = false;
  switch (init) {
    case Init::hover:
      shapes = {Shape::hover};
      break;
    case Init::circle:
      shapes = {Shape::circle};
      break;
    case Init::rhombus:
      shapes = {Shape::rhombus};
      break;
    case Init::spiral:
      shapes = {Shape::spiral};
      break;
    case Init::tour:
      with_tour = true;
      break;
    case Init::hover_point:
      with_point = true;
      break;
    case Init::best:
      shapes = {Shape::hover, Shape::circle, Shape::rhombus, Shape::spiral};
      with_tour = with_point = true;
      break;
  }
  std::vector<Candidate> out;
  const Eigen::Vector2d bs = problem.bs_world_m.head<2>();
  for (Shape s : shapes) {
    const double size_m = battery_exact_size_m(problem, s, slots);
    if (size_m < 0.0) continue;
    out.push_back({to_string(s), size_m,
                   benchmark_trajectory(s, slots, size_m, bs, problem.altitude_m,
                                        flight_limits(problem.power))});
  }
  if (with_tour && data.tour) {
    TourTrajectory t = tour_trajectory(problem, *data.tour, slots);
    if (!t.position_m.empty()) out.push_back({"tour", 0.0, std::move(t.position_m)});
  }
  if (with_point && data.hover_point) {
    std::vector<Eigen::Vector3d> q = hover_point_trajectory(problem, *data.hover_point, slots);
    if (!q.empty()) out.push_back({"hover_point", 0.0, std::move(q)});
  }
  return out;
}

// Algorithm 1 for one N: steps 3-13.
Alg1Outcome alg1_for_slots(const Problem& problem, const PlannerOptions& options, int slots,
                           const InitData& data) {
  Alg1Outcome out;
  std::vector<Candidate> cands = initial_trajectories(problem, options.init, slots, data);
  if (cands.empty()) {
    std::ostringstream msg;
    msg << "alg1: " << slots << " slots do not fit the battery of "
        << problem.power.battery_j / 3600.0 << " Wh even when hovering";
    throw PlanError(msg.str());
  }
  // Step 3. With several candidates (init = best), `best` picks by a screening schedule:
  // lp_rounding_schedule, the heuristic start of the MILP, which on the reference instance
  // ranks the candidates as the MILP does at 1/5 of its cost (the LP-free greedy_schedule
  // misranks those within about 1% of each other); ties keep the earlier candidate. Only
  // the chosen one gets the optimal schedule A^0 (the first PA.2 of step 5), so r_min of
  // Algorithm 1 is never below that of its own Q_init with the optimal schedule, though it
  // could be below that of a candidate screened out.
  std::size_t chosen = 0;
  if (cands.size() > 1) {
    double best_bits = -1.0;
    for (std::size_t i = 0; i < cands.size(); ++i) {
      Eigen::MatrixXd rate, relay;
      link_tables(problem, cands[i].position_m, rate, relay);
      const double r = lp_rounding_schedule(rate, problem.power.slot_s).r_min_bits;
      if (r > best_bits) best_bits = r, chosen = i;
    }
  }
  out.plan.slot_s = problem.power.slot_s;
  out.plan.position_m = std::move(cands[chosen].position_m);
  schedule_plan(problem, out.plan, ScheduleKind::optimal, options.milp);
  out.plan.summary.size_m = cands[chosen].size_m;
  out.plan.summary.init = cands[chosen].init;
  Plan& plan = out.plan;
  plan.iterations_r_min_bits = {plan.summary.r_min_bits};
  out.termination = "iteration limit";
  int sca_steps = 0;
  for (int i = 0; i < options.outer_iterations; ++i) {
    throw_if_cancelled(options.cancel);
    report_progress(options.progress, {"planning: Algorithm 1 at one N", double(i),
                                       double(options.outer_iterations), "outer iterations"});
    const double before = plan.summary.r_min_bits;
    // Steps 6-9: SCA on Q for the schedule A^i.
    const ScaResult sca = sca_trajectory(problem, plan.position_m, plan.served_gn,
                                         options.inner_iterations, options.sca);
    sca_steps += sca.steps;
    plan.position_m = sca.position_m;
    evaluate_plan(problem, plan);
    // Step 5 of the next round (and step 12): PA.2 for the new trajectory. Kept only
    // if it does not lower r_min (a time-limited MILP could) and still fits C4 (the
    // relay power of newly served slots).
    Plan trial = plan;
    schedule_plan(problem, trial, ScheduleKind::optimal, options.milp);
    if (trial.summary.r_min_bits >= plan.summary.r_min_bits &&
        trial.summary.energy_j <= problem.power.battery_j) {
      plan = std::move(trial);
    }
    plan.iterations_r_min_bits.push_back(plan.summary.r_min_bits);
    ++out.outer;
    const double gain = plan.summary.r_min_bits - before;
    if (!(gain > options.outer_tolerance * std::max(plan.summary.r_min_bits, 1.0))) {
      out.termination = "alternation converged (SCA: " + sca.termination + ")";
      break;
    }
  }
  plan.summary.sca_steps = sca_steps;
  return out;
}

}  // namespace

int search_slots(int n_lo, int n_hi, NSearch mode, const BatchValues& values,
                 std::map<int, double>& trace) {
  // Evaluates the slot counts of `ns` not in the trace yet, all at once.
  auto eval = [&](std::vector<int> ns) {
    std::sort(ns.begin(), ns.end());
    ns.erase(std::unique(ns.begin(), ns.end()), ns.end());
    std::erase_if(ns, [&](int n) { return trace.count(n) > 0; });
    if (ns.empty()) return;
    const std::vector<double> v = values(ns);
    if (v.size() != ns.size()) throw std::logic_error("search_slots: one value per slot count");
    for (std::size_t i = 0; i < ns.size(); ++i) trace.emplace(ns[i], v[i]);
  };
  auto f = [&](int n) { return trace.at(n); };
  auto best_of_trace = [&] {
    int best = n_lo;
    double bv = -1.0;
    for (const auto& [n, v] : trace) {
      if (v > bv) bv = v, best = n;  // map order: smallest N wins ties
    }
    return best;
  };
  auto range = [](int a, int b) {
    std::vector<int> ns;
    for (int n = a; n <= b; ++n) ns.push_back(n);
    return ns;
  };
  if (mode == NSearch::exhaustive || n_hi - n_lo <= 8) {
    eval(range(n_lo, n_hi));
    return best_of_trace();
  }
  // Coarse grid first (plateaus of r_min = 0 would mislead a bare golden section),
  // then golden section inside the bracket around the best grid point, then a local
  // hill climb. Each stage asks for the slot counts it needs whatever their values, as one
  // batch, so the evaluated set is that of a one-at-a-time search.
  constexpr int kGrid = 7;
  std::vector<int> grid;
  for (int g = 0; g < kGrid; ++g) {
    grid.push_back(
        n_lo + static_cast<int>(std::lround(static_cast<double>(g) * (n_hi - n_lo) / (kGrid - 1))));
  }
  eval(grid);
  int gi = 0;
  for (int g = 0; g < kGrid; ++g) {
    if (f(grid[static_cast<std::size_t>(g)]) > f(grid[static_cast<std::size_t>(gi)])) gi = g;
  }
  int a = grid[static_cast<std::size_t>(std::max(gi - 1, 0))];
  int b = grid[static_cast<std::size_t>(std::min(gi + 1, kGrid - 1))];
  constexpr double kInvPhi = 0.6180339887498949;
  while (b - a > 3) {
    int m1 = b - static_cast<int>(std::lround(kInvPhi * (b - a)));
    int m2 = a + static_cast<int>(std::lround(kInvPhi * (b - a)));
    if (m1 >= m2) m1 = m2 - 1;
    eval({m1, m2});
    if (f(m1) >= f(m2)) {
      b = m2;
    } else {
      a = m1;
    }
  }
  eval(range(a, b));
  // The climb looks kLocal slot counts either side: Algorithm 1's r_min(N) is unimodal only
  // in the large, with dips of single N (a local SCA/MILP outcome) that stop a unit climb.
  constexpr int kLocal = 4;
  for (int best = best_of_trace();;) {
    std::vector<int> around;
    for (int d = -kLocal; d <= kLocal; ++d) {
      const int n = best + d;
      if (d != 0 && n >= n_lo && n <= n_hi) around.push_back(n);
    }
    eval(around);
    const int again = best_of_trace();
    if (again == best) return best;
    best = again;
  }
}

int search_slots(int n_lo, int n_hi, NSearch mode, const std::function<double(int)>& value,
                 std::map<int, double>& trace) {
  return search_slots(
      n_lo, n_hi, mode,
      [&](const std::vector<int>& ns) {
        std::vector<double> v;
        for (int n : ns) v.push_back(value(n));
        return v;
      },
      trace);
}

int planner_threads(const PlannerOptions& options) {
  if (options.threads < 0) {
    throw std::invalid_argument("planner threads must be >= 0 (0: every core), got " +
                                std::to_string(options.threads));
  }
  if (options.threads > 0) return options.threads;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void run_batch(std::size_t count, int threads, const CancelCheck& cancel,
               const ProgressReport& progress, const BatchItem& item,
               const std::function<void(std::size_t)>& finished) {
  const std::size_t workers = std::min(count, static_cast<std::size_t>(std::max(threads, 1)));
  if (workers <= 1) {
    const BatchContext here{cancel, progress, false};
    for (std::size_t i = 0; i < count; ++i) item(i, here);
    return;
  }
  std::mutex mu;
  std::condition_variable cv;
  std::atomic<bool> stop{false};
  std::atomic<std::size_t> next{0};
  std::size_t done = 0, running = workers;
  std::size_t first_error = count;  // earliest item (in batch order) that threw
  std::exception_ptr error;
  // The latest progress of a worker, reported from this thread (reports are not re-entrant).
  std::optional<Progress> pending;
  const CancelCheck worker_cancel = [&stop] { return stop.load(std::memory_order_relaxed); };
  const ProgressReport worker_progress = [&](const Progress& p) {
    const std::lock_guard lock(mu);
    pending = p;
  };
  const ProgressReport no_progress;
  const BatchContext worker_ctx{worker_cancel, progress ? worker_progress : no_progress, true};
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count || stop.load()) break;
      {
        // Items after a failed one are skipped, those before it still run: the error
        // rethrown is the one a one-thread run meets first.
        const std::lock_guard lock(mu);
        if (i > first_error) break;
      }
      try {
        item(i, worker_ctx);
      } catch (...) {
        const std::lock_guard lock(mu);
        if (i < first_error) first_error = i, error = std::current_exception();
      }
      const std::lock_guard lock(mu);
      ++done;
      cv.notify_one();
    }
    const std::lock_guard lock(mu);
    --running;
    cv.notify_one();
  };
  std::exception_ptr caller_error;  // from cancel, progress or finished on this thread
  bool cancelled = false;
  {
    std::vector<std::jthread> pool;
    // Whatever leaves this scope, the workers stop taking items before they are joined.
    struct StopOnExit {
      std::atomic<bool>& stop;
      ~StopOnExit() { stop = true; }
    } stop_on_exit{stop};
    for (std::size_t t = 0; t < workers; ++t) pool.emplace_back(worker);
    std::unique_lock lock(mu);
    std::size_t reported = 0;
    try {
      while (running > 0) {
        cv.wait_for(lock, std::chrono::milliseconds(20));
        std::optional<Progress> p = std::exchange(pending, std::nullopt);
        const std::size_t now_done = done;
        lock.unlock();
        if (p) report_progress(progress, *p);
        if (now_done != reported && finished) finished(reported = now_done);
        if (!cancelled && cancel && cancel()) cancelled = true, stop = true;
        lock.lock();
      }
    } catch (...) {
      caller_error = std::current_exception();
      stop = true;
      if (!lock.owns_lock()) lock.lock();
      cv.wait(lock, [&] { return running == 0; });
    }
  }
  if (caller_error) std::rethrow_exception(caller_error);
  if (cancelled) throw Cancelled();
  if (error) std::rethrow_exception(error);
}

void check_servable(const Problem& problem) {
  const double half = 0.5 * problem.area_side_m;
  const Eigen::Vector2d bs = problem.bs_world_m.head<2>();
  constexpr int kGrid = 41;
  for (std::size_t k = 0; k < problem.gn_world_m.size(); ++k) {
    const Eigen::Vector3d& g = problem.gn_world_m[k];
    double best_snr = 0.0;
    auto probe = [&](Eigen::Vector2d xy) {
      xy = xy.cwiseMax(-half).cwiseMin(half);
      const radio::LinkSample s = radio::evaluate(
          problem.link, g, Eigen::Vector3d(xy.x(), xy.y(), problem.altitude_m), problem.bs_world_m);
      best_snr = std::max(best_snr, s.snr);
    };
    for (int i = 0; i <= 200; ++i) probe(bs + (g.head<2>() - bs) * (i / 200.0));
    for (int i = 0; i < kGrid; ++i) {
      for (int j = 0; j < kGrid; ++j) {
        probe(Eigen::Vector2d(-half + 2.0 * half * i / (kGrid - 1),
                              -half + 2.0 * half * j / (kGrid - 1)));
      }
    }
    if (!(best_snr >= problem.link.params.snr_threshold)) {
      std::ostringstream msg;
      msg << "GN " << k << " at (" << g.x() << ", " << g.y()
          << ") m cannot be served: its best SNR "
          << "from any position of the area at " << problem.altitude_m << " m is "
          << linear_to_db(best_snr) << " dB, below the threshold of "
          << linear_to_db(problem.link.params.snr_threshold) << " dB";
      throw PlanError(msg.str());
    }
  }
}

namespace {

double r_min_of(const Plan& p) {
  return p.summary.r_min_bits;
}
double r_min_of(const Alg1Outcome& o) {
  return o.plan.summary.r_min_bits;
}

// The N search with value(N) = r_min of plan_at(N, cancel, progress): each batch of slot
// counts is planned on up to planner_threads(options) threads, largest N first (they take
// longest). plan_at must be a pure function of N (its plan may not depend on which other N
// were planned, or on which thread), so the result is the same for any thread count.
template <class Outcome, class PlanAt>
int search_and_plan(const PlannerOptions& options, int n_lo, int n_hi, const PlanAt& plan_at,
                    std::map<int, Outcome>& outcomes, std::map<int, double>& trace) {
  const int threads = planner_threads(options);
  const double total = options.n_search == NSearch::exhaustive ? double(n_hi - n_lo + 1) : 0.0;
  return search_slots(
      n_lo, n_hi, options.n_search,
      [&](const std::vector<int>& ns) {
        const std::vector<int> order(ns.rbegin(), ns.rend());
        std::vector<std::optional<Outcome>> out(order.size());
        const double before = double(outcomes.size());
        auto report = [&](double done) {
          report_progress(options.progress, {"planning", before + done, total, "slot counts"});
        };
        run_batch(
            order.size(), threads, options.cancel, options.progress,
            [&](std::size_t i, const BatchContext& ctx) {
              throw_if_cancelled(ctx.cancel);
              if (!ctx.worker) report(double(i));
              out[i].emplace(plan_at(order[i], ctx.cancel, ctx.progress));
            },
            [&](std::size_t done) { report(double(done)); });
        std::vector<double> v(ns.size());
        for (std::size_t i = 0; i < order.size(); ++i) {
          v[order.size() - 1 - i] = r_min_of(*out[i]);
          outcomes.emplace(order[i], std::move(*out[i]));
        }
        return v;
      },
      trace);
}

}  // namespace

Plan plan_benchmark(const Problem& problem, const PlannerOptions& options, int shape_index) {
  const auto shape = static_cast<Shape>(shape_index);
  int n_lo = 0, n_hi = 0;
  slot_range(problem, n_lo, n_hi);
  std::map<int, Plan> plans;
  std::map<int, double> trace;
  const int best = search_and_plan(
      options, n_lo, n_hi,
      [&](int n, const CancelCheck&, const ProgressReport&) {
        return benchmark_plan(problem, shape, n, options.schedule, options.milp);
      },
      plans, trace);
  Plan plan = std::move(plans.at(best));
  fill_sweep(plan, trace);
  std::ostringstream t;
  t << to_string(shape) << ": best of " << trace.size() << " slot counts ("
    << to_string(options.n_search) << " search), size " << plan.summary.size_m
    << " m uses the battery";
  plan.summary.termination = t.str();
  return plan;
}

Plan plan_alg1(const Problem& problem, const PlannerOptions& options) {
  check_servable(problem);
  int n_lo = 0, n_hi = 0;
  slot_range(problem, n_lo, n_hi);
  const bool with_tour = options.init == Init::tour || options.init == Init::best;
  const bool with_point = options.init == Init::hover_point || options.init == Init::best;
  const Tour tour = with_tour ? make_tour(problem) : Tour{};
  const Eigen::Vector3d point = with_point ? max_min_hover_point(problem) : Eigen::Vector3d::Zero();
  const InitData data{with_tour ? &tour : nullptr, with_point ? &point : nullptr};
  std::map<int, Alg1Outcome> runs;
  std::map<int, double> trace;
  const int best = search_and_plan(
      options, n_lo, n_hi,
      [&](int n, const CancelCheck& cancel, const ProgressReport& progress) {
        PlannerOptions o = options;
        o.cancel = cancel;
        o.progress = progress;
        return alg1_for_slots(problem, o, n, data);
      },
      runs, trace);
  Alg1Outcome& o = runs.at(best);
  Plan plan = std::move(o.plan);
  fill_sweep(plan, trace);
  plan.summary.iterations = o.outer;
  // A max-min rate of 0 is no convergence: some GN is out of reach of every plan tried.
  const std::string how = plan.summary.r_min_bits > 0.0
                              ? o.termination
                              : "no plan tried serves every GN (r_min 0; initial trajectory " +
                                    plan.summary.init + ")";
  plan.summary.termination = "alg1: " + how + "; N by " + to_string(options.n_search) +
                             " search over [" + std::to_string(n_lo) + ", " + std::to_string(n_hi) +
                             "]";
  plan.summary.size_m = 0.0;
  return plan;
}

}  // namespace skyrelay::planner::detail
