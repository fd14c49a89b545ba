// PA.2 with slot-dependent rates as a MILP solved by CBC (C API), with the LP
// relaxation solved by Clp for the reported bound. CBC/Clp types stay in this file.
//
//   max r  s.t.  sum_k a_kn <= 1            (n = 1..N, C1 of PA.2)
//                sum_n c_kn a_kn - r >= 0   (k = 1..K, C3 of PA.2), c_kn = R_kn delta_t
//                a_kn in {0, 1}             (C2 of PA.2)
//
// Only pairs with R_kn > 0 get a column: a slot whose rate is 0 (outage) can never
// raise anyone's bits, so leaving it out loses nothing and shrinks the model.
// Coefficients are in Mbit so the LP works with O(1) numbers.

#include <coin/Cbc_C_Interface.h>
#include <coin/Clp_C_Interface.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "skyrelay/planner/schedule.hpp"

namespace skyrelay::planner {
namespace {

constexpr double kBitsPerUnit = 1e6;  // model coefficients in Mbit

struct CbcDeleter {
  void operator()(Cbc_Model* m) const { Cbc_deleteModel(m); }
};
struct ClpDeleter {
  void operator()(Clp_Simplex* m) const { Clp_deleteModel(m); }
};
using CbcPtr = std::unique_ptr<Cbc_Model, CbcDeleter>;
using ClpPtr = std::unique_ptr<Clp_Simplex, ClpDeleter>;

// The model in column-compressed form, shared by the LP and the MILP.
struct ColumnModel {
  int cols = 0;
  int rows = 0;
  std::vector<CoinBigIndex> start;
  std::vector<int> index;
  std::vector<double> value;
  std::vector<double> col_lb, col_ub, obj, row_lb, row_ub;
  std::vector<int> col_k, col_n;  // (k, n) of each assignment column; r is the last column
};

ColumnModel build(const Eigen::MatrixXd& rate_bps, double slot_s) {
  const int k_count = static_cast<int>(rate_bps.rows());
  const int n_count = static_cast<int>(rate_bps.cols());
  ColumnModel m;
  m.rows = n_count + k_count;  // rows 0..N-1: slot capacity; N..N+K-1: per-GN bits
  double max_bits_unit = 0.0;
  for (int n = 0; n < n_count; ++n) {
    for (int k = 0; k < k_count; ++k) {
      const double c = rate_bps(k, n) * slot_s / kBitsPerUnit;
      if (!(c > 0.0)) continue;
      m.start.push_back(static_cast<CoinBigIndex>(m.index.size()));
      m.index.push_back(n);
      m.value.push_back(1.0);
      m.index.push_back(n_count + k);
      m.value.push_back(c);
      m.col_lb.push_back(0.0);
      m.col_ub.push_back(1.0);
      m.obj.push_back(0.0);
      m.col_k.push_back(k);
      m.col_n.push_back(n);
      max_bits_unit += c;
    }
  }
  // Column r: -1 in every per-GN row, objective 1 (maximised).
  m.start.push_back(static_cast<CoinBigIndex>(m.index.size()));
  for (int k = 0; k < k_count; ++k) {
    m.index.push_back(n_count + k);
    m.value.push_back(-1.0);
  }
  m.col_lb.push_back(0.0);
  m.col_ub.push_back(std::max(max_bits_unit, 0.0));
  m.obj.push_back(1.0);
  m.cols = static_cast<int>(m.obj.size());
  m.start.push_back(static_cast<CoinBigIndex>(m.index.size()));
  m.row_lb.assign(static_cast<std::size_t>(m.rows), 0.0);
  m.row_ub.assign(static_cast<std::size_t>(m.rows), 0.0);
  for (int n = 0; n < n_count; ++n) {
    m.row_lb[static_cast<std::size_t>(n)] = -std::numeric_limits<double>::infinity();
    m.row_ub[static_cast<std::size_t>(n)] = 1.0;
  }
  for (int k = 0; k < k_count; ++k) {
    m.row_ub[static_cast<std::size_t>(n_count + k)] = std::numeric_limits<double>::infinity();
  }
  return m;
}

// LP relaxation of PA.2: the bound reported beside the integer schedule.
double lp_bound_unit(const ColumnModel& m, std::vector<double>* solution) {
  ClpPtr lp(Clp_newModel());
  if (!lp) throw std::runtime_error("Clp_newModel failed");
  Clp_setLogLevel(lp.get(), 0);
  Clp_loadProblem(lp.get(), m.cols, m.rows, m.start.data(), m.index.data(), m.value.data(),
                  m.col_lb.data(), m.col_ub.data(), m.obj.data(), m.row_lb.data(), m.row_ub.data());
  Clp_setOptimizationDirection(lp.get(), -1.0);
  Clp_initialSolve(lp.get());
  if (!Clp_isProvenOptimal(lp.get())) {
    throw std::runtime_error("MILP schedule: LP relaxation not solved (Clp status " +
                             std::to_string(Clp_status(lp.get())) + ")");
  }
  if (solution) {
    const double* x = Clp_primalColumnSolution(lp.get());
    solution->assign(x, x + m.cols);
  }
  return Clp_objectiveValue(lp.get());
}

// A max-min schedule by greedy filling: the GN with the fewest bits so far takes its best
// free slot, until no GN has a usable free slot. Deterministic and cheap (O(K N log N)); it
// is the incumbent whenever CBC stops (time limit) without a better one, so a loaded machine
// or a short limit never turns into an all-idle schedule.
std::vector<int> greedy_schedule(const Eigen::MatrixXd& rate_bps) {
  const auto k_count = static_cast<int>(rate_bps.rows());
  const auto n_count = static_cast<int>(rate_bps.cols());
  std::vector<std::vector<int>> order(static_cast<std::size_t>(k_count));
  for (int k = 0; k < k_count; ++k) {
    auto& o = order[static_cast<std::size_t>(k)];
    for (int n = 0; n < n_count; ++n) {
      if (rate_bps(k, n) > 0.0) o.push_back(n);
    }
    std::stable_sort(o.begin(), o.end(),
                     [&](int a, int b) { return rate_bps(k, a) > rate_bps(k, b); });
  }
  std::vector<int> served(static_cast<std::size_t>(n_count), -1);
  std::vector<std::size_t> next(static_cast<std::size_t>(k_count), 0);
  std::vector<double> bits(static_cast<std::size_t>(k_count), 0.0);
  for (;;) {
    int pick = -1;
    for (int k = 0; k < k_count; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      auto& o = order[ku];
      while (next[ku] < o.size() && served[static_cast<std::size_t>(o[next[ku]])] >= 0) ++next[ku];
      if (next[ku] == o.size()) continue;
      if (pick < 0 || bits[ku] < bits[static_cast<std::size_t>(pick)]) pick = k;
    }
    if (pick < 0) break;
    const auto pu = static_cast<std::size_t>(pick);
    const int n = order[pu][next[pu]++];
    served[static_cast<std::size_t>(n)] = pick;
    bits[pu] += rate_bps(pick, n);
  }
  return served;
}

}  // namespace

ScheduleResult optimal_schedule_milp(const Eigen::MatrixXd& rate_bps, double slot_s,
                                     const MilpOptions& options) {
  const int k_count = static_cast<int>(rate_bps.rows());
  const int n_count = static_cast<int>(rate_bps.cols());
  ScheduleResult r;
  r.method = "milp";
  r.served_gn.assign(static_cast<std::size_t>(n_count), -1);
  const ColumnModel m = build(rate_bps, slot_s);

  const double lp_unit = lp_bound_unit(m, nullptr);
  r.upper_bound_bits = std::max(lp_unit, 0.0) * kBitsPerUnit;

  // With a zero LP bound (some GN has no usable slot) every schedule is optimal;
  // no branch and bound needed. Serve each slot's best GN so the bits are not wasted.
  if (!(lp_unit > 1e-12) || k_count == 0) {
    for (int n = 0; n < n_count; ++n) {
      int best = -1;
      for (int k = 0; k < k_count; ++k) {
        if (rate_bps(k, n) > 0.0 && (best < 0 || rate_bps(k, n) > rate_bps(best, n))) best = k;
      }
      r.served_gn[static_cast<std::size_t>(n)] = best;
    }
    r.status = "optimal";
    r.gn_bits = delivered_bits(rate_bps, r.served_gn, slot_s);
    r.r_min_bits = k_count > 0 ? r.gn_bits.minCoeff() : 0.0;
    r.gap = 0.0;
    return r;
  }

  CbcPtr mip(Cbc_newModel());
  if (!mip) throw std::runtime_error("Cbc_newModel failed");
  Cbc_loadProblem(mip.get(), m.cols, m.rows, m.start.data(), m.index.data(), m.value.data(),
                  m.col_lb.data(), m.col_ub.data(), m.obj.data(), m.row_lb.data(), m.row_ub.data());
  Cbc_setObjSense(mip.get(), -1.0);
  for (int c = 0; c + 1 < m.cols; ++c) Cbc_setInteger(mip.get(), c);
  Cbc_setLogLevel(mip.get(), 0);
  Cbc_setParameter(mip.get(), "log", "0");
  Cbc_setParameter(mip.get(), "slog", "0");
  Cbc_setMaximumSeconds(mip.get(), std::max(options.time_limit_s, 0.01));
  Cbc_setAllowableFractionGap(mip.get(), std::max(options.relative_gap, 0.0));
  if (options.max_nodes > 0) Cbc_setMaximumNodes(mip.get(), options.max_nodes);
  Cbc_solve(mip.get());
  const double* x = Cbc_getColSolution(mip.get());
  const bool have_solution = x != nullptr && Cbc_bestSolution(mip.get()) != nullptr;
  if (have_solution && !Cbc_isProvenInfeasible(mip.get())) {
    for (int c = 0; c + 1 < m.cols; ++c) {
      if (x[c] > 0.5) {
        r.served_gn[static_cast<std::size_t>(m.col_n[static_cast<std::size_t>(c)])] =
            m.col_k[static_cast<std::size_t>(c)];
      }
    }
  }
  if (Cbc_isProvenOptimal(mip.get()) && have_solution) {
    r.status = "optimal";
  } else if (Cbc_isSecondsLimitReached(mip.get())) {
    r.status = "time-limit";
  } else if (Cbc_isNodeLimitReached(mip.get())) {
    r.status = "node-limit";
  } else {
    r.status = have_solution ? "feasible" : "no-incumbent";
  }
  r.gn_bits = delivered_bits(rate_bps, r.served_gn, slot_s);
  r.r_min_bits = r.gn_bits.minCoeff();
  if (r.status != "optimal") {
    // Stopped early: keep the better of CBC's incumbent and the greedy schedule.
    std::vector<int> greedy = greedy_schedule(rate_bps);
    const Eigen::VectorXd greedy_bits = delivered_bits(rate_bps, greedy, slot_s);
    if (!have_solution || greedy_bits.minCoeff() > r.r_min_bits) {
      r.served_gn = std::move(greedy);
      r.gn_bits = greedy_bits;
      r.r_min_bits = greedy_bits.minCoeff();
      r.status += "+greedy";
    }
  }
  r.gap = (r.upper_bound_bits - r.r_min_bits) / r.upper_bound_bits;
  return r;
}

}  // namespace skyrelay::planner
