#pragma once
// Planner internals shared by plan.cpp, trajectory.cpp, sca.cpp and alg1.cpp.

#include <cstddef>
#include <functional>
#include <map>
#include <vector>

#include "skyrelay/common/cancel.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/planner/schedule.hpp"

namespace skyrelay::planner::detail {

/// Schedules plan.position_m with the chosen kind, stores the schedule's status and
/// bound in the summary and evaluates the plan (energy, bits, r_min).
void schedule_plan(const Problem& problem, Plan& plan, ScheduleKind kind, const MilpOptions& milp);

/// Values of a batch of distinct slot counts not evaluated before, in the batch's order.
using BatchValues = std::function<std::vector<double>(const std::vector<int>&)>;

/// Searches N in [n_lo, n_hi] for the largest value(N). Every evaluated N is recorded
/// in `trace` (N -> value). Returns the best N (smallest N on ties). The search asks for
/// values in batches (exhaustive: one; fast: the grid, each golden-section pair, the
/// bracket, each round of the climb), each holding what a one-at-a-time search would
/// evaluate there whatever the values, so the evaluated set depends only on the values.
int search_slots(int n_lo, int n_hi, NSearch mode, const BatchValues& values,
                 std::map<int, double>& trace);
/// The same, one N at a time.
int search_slots(int n_lo, int n_hi, NSearch mode, const std::function<double(int)>& value,
                 std::map<int, double>& trace);

/// options.threads resolved: 0 -> std::thread::hardware_concurrency() (at least 1).
/// Throws std::invalid_argument for a negative count.
int planner_threads(const PlannerOptions& options);

/// What an item of run_batch polls and reports to.
struct BatchContext {
  const CancelCheck& cancel;
  const ProgressReport& progress;
  bool worker = false;  ///< on a worker thread (the caller's progress gets the done count)
};
using BatchItem = std::function<void(std::size_t, const BatchContext&)>;

/// Runs item(i, ctx) for i in [0, count), in that order on the calling thread when
/// threads <= 1 or count <= 1 (ctx: `cancel` and `progress` themselves), otherwise on
/// min(threads, count) worker threads taking items in that order. With workers, `cancel`,
/// `progress` and `finished` (the number of items done, when it grows) are called on the
/// calling thread only, when an item finishes and at least every 20 ms: workers see a flag
/// set when `cancel` returns true and report into a slot forwarded to `progress`, so neither
/// callback needs to be thread-safe. Throws Cancelled once every worker has stopped (items
/// poll ctx.cancel); otherwise, if items threw, the exception of the first of them in item
/// order (items after it are skipped, those before it still run: what one thread throws).
void run_batch(std::size_t count, int threads, const CancelCheck& cancel,
               const ProgressReport& progress, const BatchItem& item,
               const std::function<void(std::size_t)>& finished = {});

/// Throws PlanError if some GN cannot be served above the SNR threshold from any
/// position of the area at the flight altitude (checked on a grid plus the GN's own
/// vertical and the segment towards the BS).
void check_servable(const Problem& problem);

/// Benchmark shapes with the (N, size) search; Algorithm 1.
Plan plan_benchmark(const Problem& problem, const PlannerOptions& options, int shape);
Plan plan_alg1(const Problem& problem, const PlannerOptions& options);

}  // namespace skyrelay::planner::detail
