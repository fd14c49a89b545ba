#pragma once
// The convex subproblem of one SCA step (PQ.4-RIS / PQ.4-FDR) in the reduced
// variables NLopt sees. Private to the planner; tests include it to check gradients.
//
// Variables x = [dc_1, ..., dc_{M-2} (xy, in units of the area side L), t (Mbit)]:
// per-slot positions are q[n] = q0[n] + (1 - w_n) dc_j + w_n dc_{j+1} with slot n in
// the control interval [n_j, n_{j+1}], dc_0 = dc_{M-1} = 0 (the ends stay above the BS,
// C1). The move is thus piecewise linear in the slot index with M knots, which keeps
// the dense solver's dimension at 2(M-2)+1 whatever N. Constraints, all <= 0:
//   [K rate rows: t - sum of the slot bounds of GN k]
//   [N-1 speed rows, C2] [1 energy row, C3/C4]
//   [C7 threshold rows and C6 box rows of the slots that the trust region lets reach them]

#include <Eigen/Core>
#include <vector>

#include "skyrelay/planner/plan.hpp"

namespace skyrelay::planner::detail {

class ScaSubproblem {
 public:
  ScaSubproblem(const Problem& problem, const std::vector<Eigen::Vector3d>& q0_world_m,
                const std::vector<int>& served_gn, const ScaOptions& options);

  int dimension() const { return n_var_; }
  int constraint_count() const { return n_con_; }
  /// x at the current trajectory (no move) with t at the surrogate's value there.
  std::vector<double> start() const;
  void bounds(std::vector<double>& lower, std::vector<double>& upper) const;

  /// -t (NLopt minimises); grad (n) may be null.
  double objective(const double* x, double* grad) const;
  /// All constraint values (m); jac is m x n row-major or null.
  void constraints(const double* x, double* c, double* jac) const;

  /// Trajectory for x, with the move scaled by `fraction` (1: the full move).
  std::vector<Eigen::Vector3d> positions(const double* x, double fraction = 1.0) const;
  /// Per-GN surrogate bits (K), the under-estimators of the true per-GN bits.
  Eigen::VectorXd surrogate_bits(const double* x) const;

 private:
  struct Branch {  // f0 + a1 (u1 - u1_0) + a2 (u2 - u2_0), bit/s/Hz
    double f0 = 0.0, a1 = 0.0, a2 = 0.0;
  };
  struct SlotBound {
    int n = 0, k = 0, branches = 1;
    Branch b[2];
    double u1_0 = 0.0, u2_0 = 0.0;
  };
  struct LinearInU {  // a1 u1 + a2 u2 - c <= 0 (C7 of one slot)
    int n = 0, k = 0;
    double a1 = 0.0, a2 = 0.0, c = 0.0;
  };
  struct BoxRow {
    int n = 0, axis = 0;
    double sign = 1.0;
  };

  Eigen::Vector2d move_m(const double* x, int n) const;
  void add_slot_grad(double* row, int n, const Eigen::Vector2d& g_m) const;
  double u1(const Eigen::Vector2d& qxy, int k) const;
  double u2(const Eigen::Vector2d& qxy) const;

  const Problem* problem_;
  ScaOptions options_;
  std::vector<Eigen::Vector3d> q0_;
  int n_slots_ = 0, n_ctrl_ = 0, n_var_ = 0, n_con_ = 0, k_count_ = 0;
  double scale_m_ = 1.0;
  std::vector<int> seg_;   // control interval j of slot n
  std::vector<double> w_;  // weight of control j+1 at slot n
  std::vector<SlotBound> slots_;
  std::vector<LinearInU> thresh_;
  std::vector<BoxRow> box_;
  double mbit_per_unit_rate_ = 1.0;  // B delta_t / 1e6
  double relay_energy_j_ = 0.0;
  double margin_ = 1e-7;
};

}  // namespace skyrelay::planner::detail
