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
//   [1 energy row, C3/C4] [speed rows, C2] [acceleration rows, |second difference| <= a dt^2]
//   [C7 threshold rows and C6 box rows of the slots that the trust region lets reach them]

#include <Eigen/Core>
#include <vector>

#include "skyrelay/planner/plan.hpp"

namespace skyrelay::planner::detail {

class ScaSubproblem {
 public:
  ScaSubproblem(const Problem& problem, const std::vector<Eigen::Vector3d>& q0_world_m,
                const std::vector<int>& served_gn, const ScaOptions& options,
                double knot_phase = 0.0);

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
  /// Rows [begin, begin + count) of constraints() are those under which the surrogate
  /// bounds the true bits from below: C7 (threshold) and the tracked relay power's P_max.
  int threshold_row_begin() const {
    return k_count_ + 1 + static_cast<int>(speed_rows_.size()) +
           static_cast<int>(accel_rows_.size());
  }
  int threshold_row_count() const { return static_cast<int>(thresh_.size()) + tracking_rows_; }
  /// Slots n whose C2 row (q[n] - q[n-1]) is kept; the others cannot bind inside the
  /// trust region.
  const std::vector<int>& speed_row_slots() const { return speed_rows_; }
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
  // FDR slot with the relay power tracking the move (RelayPowerBound::tracking). With
  // delta_i = (u_i - u_i0) / u_i0 >= ln(u_i / u_i0) and P_u = P_u0 e^{p/2 (delta_2 - delta_1)}:
  //   z1 = ln(gamma1_0 (b P_u0 + s)) - p delta_1 - ln(b P_u e^{...} + s),  z2 = z2_0 - p/2 (d1 +
  //   d2)
  // are concave lower bounds of ln gamma_i, and rate >= min_i f(z_i0) + f'(z_i0) (z_i - z_i0).
  struct TrackingSlot {
    int n = 0, k = 0;
    double u1_0 = 0.0, u2_0 = 0.0;
    double ln_num1 = 0.0;  // ln gamma1_0 + ln(b P_u0 + s)
    double b_pu0 = 0.0;    // A_t G_r omega P_u0, W
    double z0[2] = {0.0, 0.0}, f0[2] = {0.0, 0.0}, df0[2] = {0.0, 0.0};
    double ln_headroom = 0.0;     // ln(P_max / P_u0)
    bool c7[2] = {false, false};  // threshold rows z_i >= ln gamma_thr kept
    bool power_row = false;       // P_u <= P_max row kept
  };
  void tracking_terms(const TrackingSlot& ts, const Eigen::Vector2d& q, double z[2],
                      Eigen::Vector2d dz[2]) const;

  // Energy of the trajectory q (N xy positions) in J, and its gradient in q (J/m) if
  // grad is not null: eq. (14) with eq. (20) (paper), the kinematic thrust model, Zeng's
  // eq. (12) (zeng) or the vehicle's steady-flight power (physics).
  double flight_energy_j(const std::vector<Eigen::Vector2d>& q,
                         std::vector<Eigen::Vector2d>* grad) const;
  double physics_flight_energy_j(const std::vector<Eigen::Vector2d>& q,
                                 std::vector<Eigen::Vector2d>* grad) const;

  Eigen::Vector2d move_m(const double* x, int n) const;
  double control_weight(int n, int c) const;  // weight of control point c in slot n's move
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
  std::vector<int> speed_rows_;  // slots n whose C2 row (q[n] - q[n-1]) can bind
  std::vector<int> accel_rows_;  // slots n whose acceleration row can bind
  std::vector<TrackingSlot> tracking_;
  int tracking_rows_ = 0;
  double mbit_per_unit_rate_ = 1.0;  // B delta_t / 1e6
  double relay_energy_j_ = 0.0;
  double margin_ = 1e-7;
};

}  // namespace skyrelay::planner::detail
