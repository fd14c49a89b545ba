#pragma once
// TDMA schedules (problem PA.2): which GN the UAV serves in each slot.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace skyrelay::planner {

/// A schedule and what it achieves. Numerical outcomes are data, never silent.
struct ScheduleResult {
  std::vector<int> served_gn;     ///< per slot: GN index in [0, K), or -1 for an idle slot
  Eigen::VectorXd gn_bits;        ///< bits delivered to each GN (K)
  double r_min_bits = 0.0;        ///< min over GNs of gn_bits
  double upper_bound_bits = 0.0;  ///< LP-relaxation bound on r_min for the same rates
  double gap = 0.0;               ///< (upper_bound - r_min) / upper_bound, 0 if bound is 0
  /// "benchmark", "exact-constant-rate", "milp", "greedy", "lp-rounding"
  std::string method;
  /// "optimal": proven within the requested relative gap by branch and bound (or the bound
  /// is 0, so every schedule is optimal). "optimal-within-gap": the heuristic schedule is
  /// already within the requested gap of the LP bound, so branch and bound was skipped
  /// (`gap` says how close). "node-limit", "time-limit": branch and bound stopped early and
  /// its incumbent is returned. "feasible": no optimality claim. "no-incumbent": branch and
  /// bound found none. Suffix "+heuristic" (formerly "+greedy"): branch and bound ended
  /// with nothing as good as the heuristic schedule it started from, which is returned.
  std::string status;
};

/// Bits that each GN receives under `served_gn` for per-slot rates `rate_bps` (K x N).
Eigen::VectorXd delivered_bits(const Eigen::MatrixXd& rate_bps, const std::vector<int>& served_gn,
                               double slot_s);

/// Benchmark schedule of Sec. IV: floor(N/K) consecutive slots per GN; each block
/// serves the not-yet-served GN nearest to the UAV at the block's first slot.
/// Remaining N - K floor(N/K) slots stay idle. q_world_m has N entries.
ScheduleResult benchmark_schedule(const std::vector<Eigen::Vector3d>& q_world_m,
                                  const std::vector<Eigen::Vector3d>& gn_world_m,
                                  const Eigen::MatrixXd& rate_bps, double slot_s);

/// Exact max-min schedule when each GN's rate is the same in every slot (hovering):
/// the slot goes, one at a time, to the GN with the fewest bits so far, which is
/// optimal for max_k min n_k R_k with sum n_k <= N. Slots are laid out GN by GN in
/// order of rate (best link first). rate_bps_per_gn has K entries.
ScheduleResult optimal_schedule_constant_rate(const Eigen::VectorXd& rate_bps_per_gn, int slots,
                                              double slot_s);

/// Limits of the MILP schedule solver (PA.2 with slot-dependent rates).
struct MilpOptions {
  double time_limit_s = 30.0;  ///< wall-clock limit; the incumbent is returned at the limit
  double relative_gap = 1e-6;  ///< stop when (bound - incumbent) / bound is below this
  /// Branch-and-bound node limit (<= 0: none). Unlike the time limit it does not depend on
  /// the machine or its load, so a result stopped by it is reproducible.
  int max_nodes = 0;
};

/// Max-min schedule by greedy filling: the GN with the fewest bits so far takes its best free
/// slot until no GN has a usable one. Cheap (O(K N log N)), deterministic. No bound is
/// computed (upper_bound_bits and gap are 0). Status "feasible".
ScheduleResult greedy_schedule(const Eigen::MatrixXd& rate_bps, double slot_s);

/// The heuristic schedule that optimal_schedule_milp starts branch and bound from: the better
/// of the greedy schedule and the rounded LP-relaxation vertex, each improved by a local
/// search (slot moves, swaps and two-step chains that raise the poorest GN). Never worse than
/// greedy_schedule; deterministic. upper_bound_bits is the LP bound. Status "feasible"
/// ("optimal" when some GN has no usable slot, so r_min = 0 for every schedule).
ScheduleResult lp_rounding_schedule(const Eigen::MatrixXd& rate_bps, double slot_s);

/// Exact max-min schedule for slot-dependent rates (K x N): PA.2 as a MILP. CBC starts from
/// lp_rounding_schedule's schedule and is skipped when that is within options.relative_gap
/// of the LP bound. Never worse than greedy_schedule, whatever the limits.
/// Thread safety: callable from many threads at once; each call builds its own Clp and CBC
/// models (CbcModel, not CBC's command-line driver, which keeps global state). The CBC solves
/// themselves run one at a time per process, under a mutex: on the 2-core reference machine
/// concurrent solves cost more CPU time than serial ones, and CBC is about a tenth of
/// Algorithm 1's time, so threads rarely wait (docs/PERFORMANCE.md).
ScheduleResult optimal_schedule_milp(const Eigen::MatrixXd& rate_bps, double slot_s,
                                     const MilpOptions& options);

/// Extra terms of PA.2 for the rest of a flight (in-flight re-scheduling, replan.hpp). With
/// b_k the bits GN k already has and e_kn the energy of serving k in slot n, the problem is
///   max r  s.t.  sum_k a_kn <= 1,  b_k + sum_n c_kn a_kn >= r,  sum_kn e_kn a_kn <= E_budget,
/// a_kn in {0, 1}. Empty members leave their term out (b = 0, no energy row).
struct ScheduleTerms {
  Eigen::VectorXd base_bits;     ///< b_k, bits (K), >= 0
  Eigen::MatrixXd energy_j;      ///< e_kn, J (K x N), >= 0
  double energy_budget_j = 0.0;  ///< E_budget, J; used only with energy_j
};

/// optimal_schedule_milp with ScheduleTerms: the heuristics start every GN from b_k (a schedule
/// that breaks the energy row is repaired by idling slots of the GNs with the most bits first),
/// the LP bound and CBC include both terms. The result's gn_bits and r_min_bits are totals,
/// b_k included. Throws std::invalid_argument for terms of the wrong size or a negative or
/// non-finite value.
ScheduleResult optimal_schedule_milp(const Eigen::MatrixXd& rate_bps, double slot_s,
                                     const MilpOptions& options, const ScheduleTerms& terms);

/// PA.2: the constant-rate fast path when rates do not depend on the slot, else the MILP.
ScheduleResult optimal_schedule(const Eigen::MatrixXd& rate_bps, double slot_s,
                                const MilpOptions& options = {});

/// True if every row of rate_bps (K x N) is constant across slots (relative 1e-12).
bool rates_constant_in_time(const Eigen::MatrixXd& rate_bps);

}  // namespace skyrelay::planner
