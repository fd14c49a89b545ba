#pragma once
// Planner internals shared by plan.cpp, trajectory.cpp, sca.cpp and alg1.cpp.

#include <functional>
#include <map>
#include <vector>

#include "skyrelay/planner/plan.hpp"
#include "skyrelay/planner/schedule.hpp"

namespace skyrelay::planner::detail {

/// Schedules plan.position_m with the chosen kind, stores the schedule's status and
/// bound in the summary and evaluates the plan (energy, bits, r_min).
void schedule_plan(const Problem& problem, Plan& plan, ScheduleKind kind, const MilpOptions& milp);

/// Searches N in [n_lo, n_hi] for the largest value(N). Every evaluated N is recorded
/// in `trace` (N -> value). Returns the best N (smallest N on ties).
int search_slots(int n_lo, int n_hi, NSearch mode, const std::function<double(int)>& value,
                 std::map<int, double>& trace);

/// Throws PlanError if some GN cannot be served above the SNR threshold from any
/// position of the area at the flight altitude (checked on a grid plus the GN's own
/// vertical and the segment towards the BS).
void check_servable(const Problem& problem);

/// Benchmark shapes with the (N, size) search; Algorithm 1.
Plan plan_benchmark(const Problem& problem, const PlannerOptions& options, int shape);
Plan plan_alg1(const Problem& problem, const PlannerOptions& options);

}  // namespace skyrelay::planner::detail
