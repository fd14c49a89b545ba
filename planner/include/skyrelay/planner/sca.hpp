#pragma once
// Trajectory optimisation for a fixed TDMA schedule by successive convex
// approximation: problems PQ.4-RIS and PQ.4-FDR of Sec. III, solved with NLopt.
//
// Each step replaces the rate of every served slot by a concave under-estimator that
// is tight at the current trajectory (C8: tangent of the convex function
// log2(1 + A / d^2) in d^2 for the FDR hops, or of log2(1 + A_R / (d1^2 d2^2)^{n_p/2}) in
// (ln d1^2, ln d2^2) with ln d^2 bounded above by its tangent for the RIS), keeps C1
// (closure at the BS), C2 (v <= v_max), C3/C4 (energy, eq. (14) with planner.power_model's
// thrust: eq. (20) speed weight, the kinematic thrust or Zeng's eq. (12), and the relay
// power the FDR slots draw), C6 (area box), C7 (SNR threshold) and maximises the minimum
// per-GN bound. The FDR relay power P_u follows planner.sca.relay_power: by default
// (tracking) it moves with the trajectory so the two hops stay balanced, with a convex row
// keeping it <= P_max; `fixed` holds it at the iterate's Remark 1 value, as the paper's
// PQ.4-FDR does (ScaOptions in plan.hpp). The step is then checked on the true models;
// it is accepted only if it is feasible and does not lower the true r_min (it is
// shortened by halving otherwise), so r_min never decreases along the SCA.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "skyrelay/planner/plan.hpp"

namespace skyrelay::planner {

struct ScaStepReport {
  double r_min_before_bits = 0.0;
  double r_min_after_bits = 0.0;  ///< true r_min after the accepted step (= before if rejected)
  double surrogate_bits = 0.0;    ///< optimum of the convex subproblem
  double step_fraction = 0.0;     ///< accepted fraction of the subproblem's move (0: rejected)
  double trust_region_m = 0.0;    ///< max move of a control point per axis in this step
  int evaluations = 0;            ///< NLopt evaluations
  double wall_time_s = 0.0;
  std::string solver_result;  ///< NLopt's return code
};

struct ScaResult {
  std::vector<Eigen::Vector3d> position_m;
  double r_min_bits = 0.0;  ///< true r_min of position_m with the given schedule
  int steps = 0;            ///< accepted steps
  std::string termination;  ///< "converged", "no improving step", "iteration limit"
  std::vector<ScaStepReport> trace;
};

/// True r_min (bits) of trajectory q with schedule served_gn (radio models, threshold).
double true_r_min_bits(const Problem& problem, const std::vector<Eigen::Vector3d>& q_world_m,
                       const std::vector<int>& served_gn);

/// True constraints of P1 for q with schedule served_gn, as check_plan (plan.hpp) judges every
/// flown plan: C1 closure, C2 speed, the acceleration limit, C6 box, the altitude, C4 energy
/// (relay power of the served slots by Remark 1). Empty string if feasible, else the message
/// of the first violated limit.
std::string trajectory_violation(const Problem& problem,
                                 const std::vector<Eigen::Vector3d>& q_world_m,
                                 const std::vector<int>& served_gn);

/// Runs up to max_steps SCA steps (subproblem solves, rejected ones included) from q_init
/// (which must be feasible; PlanError otherwise) for the fixed schedule served_gn. The
/// trust region starts at options.trust_region_m, doubles (up to 8x) while full steps reach
/// its edge, shrinks to the accepted fraction, and to a quarter after a rejected step; the
/// SCA stops when a step inside the region gains less than options.tolerance, or when the
/// region falls below 1/256 of its start without an improving step.
ScaResult sca_trajectory(const Problem& problem, const std::vector<Eigen::Vector3d>& q_init,
                         const std::vector<int>& served_gn, int max_steps,
                         const ScaOptions& options);

}  // namespace skyrelay::planner
