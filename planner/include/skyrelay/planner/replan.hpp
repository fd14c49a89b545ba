#pragma once
// In-flight re-scheduling (planner.replan_every_slots): the rest of a plan re-solved from what
// the flight actually delivered and the energy it actually has left. The planner knows nothing
// of physics: the caller (cosim::fly_plan) passes both in.
//
// Given the plan being flown (N slots), the first slot not yet flown n0 (slots 0..n0-1 keep
// their waypoints and schedule), the bits b_k delivered to each GN in those slots and the
// battery energy E_left at the start of slot n0:
//
//  1. Pull toward the BS. Let E_rem be the plan's own energy of slots n0..N-1 (its slot powers,
//     eq. (14), as evaluate_plan priced them). If E_left >= E_rem the waypoints stay (s = 1).
//     Otherwise (the battery runs ahead of plan, e.g. in a headwind) the remaining waypoints
//     move toward c, the point above the BS at the flight altitude:
//        q'[n] = c + sigma_n (q[n] - c),   sigma_n = max(s, 1 - (n - n0 + 1) / M),  n >= n0,
//     a ramp over M slots from the last flown waypoint q[n0-1] (sigma = 1) down to the scale s,
//     so the path stays continuous, and q'[N-1] = q[N-1] = c: the flight still ends above the
//     BS. M is the shortest ramp (1..N-n0) that keeps every remaining slot within
//     max(v_max, its speed before), the gentlest ramp if none does. s in [0, 1] is the largest
//     scale (a scan of s = k/64 from 1 down, then bisection to 1e-6 above the first that fits:
//     under the physics model the energy need not fall with s, since moving at a moderate
//     speed costs less than hovering) whose energy of slots n0..N-1 under the planner's power model
//     (planner.power_model, every slot at the FDR's P_max so that any schedule fits) is at most
//        E_target = E_left - energy_margin (E_rem - E_left),
//     i.e. the plan gives back its deficit E_rem - E_left and energy_margin times as much again
//     (by default the overrun so far is budgeted once more for the rest). The pull grows
//     continuously from none at E_left = E_rem. If no scale fits, the scan's cheapest scale:
//     under the paper's model s = 0 (the rest is flown above the BS, where the vehicle is when
//     the battery ends); under the physics model often a scale that keeps moving.
//  2. Re-schedule. PA.2 over slots n0..N-1 of the (pulled) trajectory with b_k added to GN k's
//     total (optimal_schedule_milp with ScheduleTerms) and the FDR transmit energy
//     (1 + alpha) P_u[k, n] delta_t of the served slots within the budget
//     E_left - (energy of slots n0..N-1 with the relay idle); no margin here, so that on plan
//     the stale schedule still fits (after a pull the P_max pricing leaves room anyway). The stale
//     schedule of those slots, re-priced on the same trajectory, is kept when it is at least as
//     good (so re-scheduling never lowers the planned max-min) and fits the budget.
//
// The result's r_min is min_k (b_k + planned bits of k in slots n0..N-1).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "skyrelay/planner/plan.hpp"
#include "skyrelay/planner/schedule.hpp"

namespace skyrelay::planner {

/// Where the flight stands when the rest of the plan is re-solved.
struct FlightProgress {
  int first_slot = 0;              ///< n0: slots 0..n0-1 have been flown, in [1, N)
  Eigen::VectorXd delivered_bits;  ///< b_k: bits delivered to each GN so far (K), bit
  double energy_left_j = 0.0;      ///< E_left: battery energy left at the start of slot n0, J
};

struct ReplanOptions {
  MilpOptions milp{10.0, 1e-3, 20};
  /// How many times the deficit E_rem - E_left is budgeted again on top of it (>= 0).
  double energy_margin = 1.0;
};

struct ReplanResult {
  /// The whole plan: slots 0..n0-1 exactly as before (waypoints, schedule, slot columns),
  /// n0..N-1 re-solved; gn_bits and summary.energy_j, r_min_bits re-summed over all N slots.
  Plan plan;
  double scale = 1.0;                     ///< s of the pull toward the BS (1: waypoints unchanged)
  int ramp_slots = 0;                     ///< M of the pull (0 when s = 1)
  double r_min_bits = 0.0;                ///< min_k (b_k + bits planned for k in n0..N-1), new plan
  double stale_r_min_bits = 0.0;          ///< the same for the plan before re-solving
  double remaining_energy_j = 0.0;        ///< planned energy of slots n0..N-1, new plan, J
  double stale_remaining_energy_j = 0.0;  ///< E_rem: the same for the plan before, J
  std::string schedule_status;            ///< of the PA.2 solve ("stale" if that was kept)
};

/// Re-solves slots n0..N-1 of `current` (evaluated, e.g. by make_plan) as described above.
/// Throws std::invalid_argument for n0 outside [1, N), delivered bits of the wrong size or
/// negative or non-finite, or a non-finite E_left; a negative E_left is taken as 0.
ReplanResult replan(const Problem& problem, const Plan& current, const FlightProgress& progress,
                    const ReplanOptions& options = {});

}  // namespace skyrelay::planner
