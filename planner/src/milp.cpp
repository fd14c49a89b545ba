// PA.2 with slot-dependent rates as a MILP solved by CBC (C API), with the LP
// relaxation solved by Clp for the reported bound. CBC/Clp types stay in this file.
//
//   max r  s.t.  sum_k a_kn <= 1            (n = 1..N, C1 of PA.2)
//                sum_n c_kn a_kn - r >= 0   (k = 1..K, C3 of PA.2), c_kn = R_kn delta_t
//                a_kn in {0, 1}             (C2 of PA.2)
//
// With ScheduleTerms (the rest of a flight), C3 reads b_k + sum_n c_kn a_kn - r >= 0 and an
// energy row sum_kn e_kn a_kn <= E_budget may be added.
//
// Only pairs with R_kn > 0 get a column: a slot whose rate is 0 (outage) can never
// raise anyone's bits, so leaving it out loses nothing and shrinks the model.
// Coefficients are in Mbit so the LP works with O(1) numbers.
//
// Pipeline, cheapest first (Algorithm 1 solves PA.2 for every candidate N and iteration):
//  1. greedy filling, improved by a local search;
//  2. the LP relaxation, warm-started from that schedule (its basis is primal feasible);
//  3. the LP vertex rounded slot by slot, improved by the same local search;
//  4. if the better of 1 and 3 is within the requested gap of the LP bound, stop;
//  5. otherwise CBC, with that schedule as its first incumbent (so its cutoff prunes from
//     the root) and without preprocessing, cuts, heuristics or strong branching: on these
//     models they cost far more than they return (see branch_and_bound).
// Every step is deterministic; only CBC's time limit (a safety net) depends on the clock.

#include <coin/Clp_C_Interface.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <coin/CbcModel.hpp>
#include <coin/CoinError.hpp>
#include <coin/OsiClpSolverInterface.hpp>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "skyrelay/planner/schedule.hpp"

namespace skyrelay::planner {
namespace {

constexpr double kBitsPerUnit = 1e6;  // model coefficients in Mbit

// ClpSimplex::Status values, for the warm-start basis.
constexpr int kClpBasic = 1;
constexpr int kClpAtUpperBound = 2;
constexpr int kClpAtLowerBound = 3;

struct ClpDeleter {
  void operator()(Clp_Simplex* m) const { Clp_deleteModel(m); }
};
using ClpPtr = std::unique_ptr<Clp_Simplex, ClpDeleter>;

// The model in column-compressed form, shared by the LP and the MILP.
struct ColumnModel {
  int cols = 0;
  int rows = 0;
  int gns = 0;
  std::vector<CoinBigIndex> start;
  std::vector<int> index;
  std::vector<double> value;
  std::vector<double> col_lb, col_ub, obj, row_lb, row_ub;
  std::vector<int> col_k, col_n;  // (k, n) of each assignment column; r is the last column
  std::vector<int> column_of;     // n * K + k -> assignment column, -1 if R_kn = 0
  std::vector<double> base_unit;  // b_k in model units (K; zeros without ScheduleTerms)
  bool energy_row = false;        // row N + K: sum e_kn a_kn <= E_budget

  int column(int k, int n) const {
    return column_of[static_cast<std::size_t>(n) * static_cast<std::size_t>(gns) +
                     static_cast<std::size_t>(k)];
  }
};

// The extra terms as the stages use them: b_k in rate units (bits / slot_s, the heuristics')
// and the energy row, if it can bind.
struct Terms {
  std::vector<double> base_rate;  // K; zeros without ScheduleTerms
  const Eigen::MatrixXd* energy_j = nullptr;
  double budget_j = 0.0;
};

ColumnModel build(const Eigen::MatrixXd& rate_bps, double slot_s, const Terms& terms) {
  const int k_count = static_cast<int>(rate_bps.rows());
  const int n_count = static_cast<int>(rate_bps.cols());
  ColumnModel m;
  m.gns = k_count;
  // Rows 0..N-1: slot capacity; N..N+K-1: per-GN bits; N+K: energy, with the energy row.
  m.energy_row = terms.energy_j != nullptr;
  m.rows = n_count + k_count + (m.energy_row ? 1 : 0);
  m.base_unit.assign(static_cast<std::size_t>(k_count), 0.0);
  double max_base_unit = 0.0;
  for (int k = 0; k < k_count; ++k) {
    m.base_unit[static_cast<std::size_t>(k)] =
        terms.base_rate[static_cast<std::size_t>(k)] * slot_s / kBitsPerUnit;
    max_base_unit = std::max(max_base_unit, m.base_unit[static_cast<std::size_t>(k)]);
  }
  m.column_of.assign(static_cast<std::size_t>(n_count) * static_cast<std::size_t>(k_count), -1);
  double max_bits_unit = 0.0;
  for (int n = 0; n < n_count; ++n) {
    for (int k = 0; k < k_count; ++k) {
      const double c = rate_bps(k, n) * slot_s / kBitsPerUnit;
      if (!(c > 0.0)) continue;
      m.column_of[static_cast<std::size_t>(n) * static_cast<std::size_t>(k_count) +
                  static_cast<std::size_t>(k)] = static_cast<int>(m.obj.size());
      m.start.push_back(static_cast<CoinBigIndex>(m.index.size()));
      m.index.push_back(n);
      m.value.push_back(1.0);
      m.index.push_back(n_count + k);
      m.value.push_back(c);
      if (m.energy_row && (*terms.energy_j)(k, n) > 0.0) {
        m.index.push_back(n_count + k_count);
        m.value.push_back((*terms.energy_j)(k, n));
      }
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
  m.col_ub.push_back(std::max(max_bits_unit + max_base_unit, 0.0));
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
    // b_k + sum c a - r >= 0; exactly 0 without a base, as before the terms existed.
    const double b = m.base_unit[static_cast<std::size_t>(k)];
    m.row_lb[static_cast<std::size_t>(n_count + k)] = b > 0.0 ? -b : 0.0;
    m.row_ub[static_cast<std::size_t>(n_count + k)] = std::numeric_limits<double>::infinity();
  }
  if (m.energy_row) {
    m.row_lb.back() = -std::numeric_limits<double>::infinity();
    m.row_ub.back() = terms.budget_j;
  }
  return m;
}

// Slot rows of the model (the first N rows).
int slot_rows(const ColumnModel& m) {
  return m.rows - m.gns - (m.energy_row ? 1 : 0);
}

// Poorest GN's total in rate units (bits / slot_s), b_k included.
double min_bits(const Eigen::MatrixXd& rate_bps, const std::vector<int>& served_gn,
                const std::vector<double>& base_rate) {
  if (rate_bps.rows() == 0) return 0.0;
  Eigen::VectorXd bits = delivered_bits(rate_bps, served_gn, 1.0);
  for (Eigen::Index k = 0; k < bits.size(); ++k) bits[k] += base_rate[static_cast<std::size_t>(k)];
  return bits.minCoeff();
}

// Index of the GN with the fewest bits (lowest index on ties, so the result is reproducible).
int poorest(const std::vector<double>& bits) {
  return static_cast<int>(std::min_element(bits.begin(), bits.end()) - bits.begin());
}

// Some GN without bits has no slot with a positive rate: the LP bound, and so every
// schedule's r_min, is 0.
bool some_gn_unservable(const Eigen::MatrixXd& rate_bps, const std::vector<double>& base_rate) {
  for (Eigen::Index k = 0; k < rate_bps.rows(); ++k) {
    if (!((rate_bps.row(k).array() > 0.0).any()) &&
        !(base_rate[static_cast<std::size_t>(k)] > 0.0)) {
      return true;
    }
  }
  return rate_bps.rows() == 0;
}

// Each slot to its best GN: with r_min = 0 for any schedule, at least no bit is wasted.
std::vector<int> best_gn_per_slot(const Eigen::MatrixXd& rate_bps) {
  std::vector<int> served(static_cast<std::size_t>(rate_bps.cols()), -1);
  for (Eigen::Index n = 0; n < rate_bps.cols(); ++n) {
    int best = -1;
    for (Eigen::Index k = 0; k < rate_bps.rows(); ++k) {
      if (rate_bps(k, n) > 0.0 && (best < 0 || rate_bps(k, n) > rate_bps(best, n))) {
        best = static_cast<int>(k);
      }
    }
    served[static_cast<std::size_t>(n)] = best;
  }
  return served;
}

// A max-min schedule by greedy filling: the GN with the fewest bits so far takes its best
// free slot, until no GN has a usable free slot. Deterministic and cheap (O(K N log N)).
std::vector<int> greedy_fill(const Eigen::MatrixXd& rate_bps,
                             const std::vector<double>& base_rate) {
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
  std::vector<double> bits = base_rate;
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

// Raises the poorest GN i until no neighbour does. Neighbours, best one taken each step:
//   move:  i takes slot n (idle or from GN j);
//   swap:  i takes n from j and hands one of its own slots m to j;
//   chain: i takes n from j, and j makes up with slot m (idle or from a third GN l).
// A step is taken only if every GN it changes ends strictly above b_i. The others already
// are at least b_i, so the sorted bit vector rises lexicographically: the search ends, and
// it never lowers r_min. Slots are only ever given to GNs with a positive rate there, so the
// schedule stays a point of the model (a valid MIP start). Rates and bits differ by the
// common factor slot_s, which changes no comparison.
void local_search(const Eigen::MatrixXd& rate_bps, const std::vector<double>& base_rate,
                  std::vector<int>& served) {
  const auto k_count = static_cast<int>(rate_bps.rows());
  const auto n_count = static_cast<int>(rate_bps.cols());
  if (k_count == 0) return;
  std::vector<double> bits = base_rate;
  for (int n = 0; n < n_count; ++n) {
    const int k = served[static_cast<std::size_t>(n)];
    if (k >= 0) bits[static_cast<std::size_t>(k)] += rate_bps(k, n);
  }
  auto b = [&](int k) -> double& { return bits[static_cast<std::size_t>(k)]; };
  auto owner = [&](int n) -> int& { return served[static_cast<std::size_t>(n)]; };
  enum class Kind { none, move, swap, chain };
  // Each step raises the sorted bit vector, so this cap is never reached in practice; it
  // only bounds the work should rounding ever make two steps undo each other.
  const int max_steps = 64 * (n_count + k_count);
  for (int step = 0; step < max_steps; ++step) {
    const int i = poorest(bits);
    const double b_i = b(i);
    // Strict rise, with a margin far below any rate so float noise cannot make a step.
    double best = b_i + 1e-12 * std::abs(b_i);
    Kind kind = Kind::none;
    int best_n = -1;
    int best_m = -1;
    for (int n = 0; n < n_count; ++n) {
      const int j = owner(n);
      const double gain_i = b_i + rate_bps(i, n);
      if (j == i || !(rate_bps(i, n) > 0.0) || !(gain_i > best)) continue;
      if (j < 0) {
        best = gain_i;
        kind = Kind::move;
        best_n = n;
        continue;
      }
      const double left_j = b(j) - rate_bps(j, n);
      if (std::min(gain_i, left_j) > best) {
        best = std::min(gain_i, left_j);
        kind = Kind::move;
        best_n = n;
      }
      // j is not the limit: handing j more cannot beat the plain move.
      if (left_j >= gain_i) continue;
      for (int m = 0; m < n_count; ++m) {
        const int l = owner(m);
        if (l == i) {
          const double v =
              std::min(gain_i - rate_bps(i, m), left_j + std::max(rate_bps(j, m), 0.0));
          if (v > best) {
            best = v;
            kind = Kind::swap;
            best_n = n;
            best_m = m;
          }
        } else if (l != j && rate_bps(j, m) > 0.0) {
          const double left_l =
              l < 0 ? std::numeric_limits<double>::infinity() : b(l) - rate_bps(l, m);
          const double v = std::min({gain_i, left_j + rate_bps(j, m), left_l});
          if (v > best) {
            best = v;
            kind = Kind::chain;
            best_n = n;
            best_m = m;
          }
        }
      }
    }
    if (kind == Kind::none) return;
    const int j = owner(best_n);
    if (j >= 0) b(j) -= rate_bps(j, best_n);
    b(i) += rate_bps(i, best_n);
    owner(best_n) = i;
    if (kind == Kind::swap) {
      b(i) -= rate_bps(i, best_m);
      if (rate_bps(j, best_m) > 0.0) {
        owner(best_m) = j;
        b(j) += rate_bps(j, best_m);
      } else {
        owner(best_m) = -1;  // j cannot use it: idle rather than a zero-rate assignment
      }
    } else if (kind == Kind::chain) {
      const int l = owner(best_m);
      if (l >= 0) b(l) -= rate_bps(l, best_m);
      owner(best_m) = j;
      b(j) += rate_bps(j, best_m);
    }
  }
}

// LP relaxation of PA.2: the bound reported beside the integer schedule, and the vertex
// the rounding starts from. `start` (a schedule of the model's columns) gives a primal
// feasible basis: its assignment columns, r, and the slacks of the idle slots and of every
// GN row but the poorest's. Starting there takes about a third of the pivots of a cold start.
// The schedule `served` as a point of the model: its assignment columns at 1 and r at the
// poorest GN's bits (model units), which `gn_unit` receives per GN if not null.
std::vector<double> as_columns(const ColumnModel& m, const std::vector<int>& served,
                               std::vector<double>* gn_unit = nullptr) {
  std::vector<double> x(static_cast<std::size_t>(m.cols), 0.0);
  std::vector<double> bits = m.base_unit;
  for (int n = 0; n < slot_rows(m); ++n) {
    const int k = served[static_cast<std::size_t>(n)];
    const int c = k >= 0 ? m.column(k, n) : -1;
    if (c < 0) continue;
    x[static_cast<std::size_t>(c)] = 1.0;
    // The column's second entry is its bits row (the first its slot row).
    bits[static_cast<std::size_t>(k)] +=
        m.value[static_cast<std::size_t>(m.start[static_cast<std::size_t>(c)] + 1)];
  }
  x[static_cast<std::size_t>(m.cols - 1)] = *std::min_element(bits.begin(), bits.end());
  if (gn_unit) *gn_unit = std::move(bits);
  return x;
}

// A Clp model of the LP relaxation, maximising r.
ClpPtr load_lp(const ColumnModel& m) {
  ClpPtr lp(Clp_newModel());
  if (!lp) throw std::runtime_error("Clp_newModel failed");
  Clp_setLogLevel(lp.get(), 0);
  Clp_loadProblem(lp.get(), m.cols, m.rows, m.start.data(), m.index.data(), m.value.data(),
                  m.col_lb.data(), m.col_ub.data(), m.obj.data(), m.row_lb.data(), m.row_ub.data());
  Clp_setOptimizationDirection(lp.get(), -1.0);
  return lp;
}

// The optimal basis of the LP relaxation in Clp's status codes (ClpSimplex::Status), which
// starts branch and bound's root LP where the relaxation ended.
struct LpBasis {
  std::vector<int> column, row;
};

double solve_lp(const ColumnModel& m, const std::vector<int>& start, std::vector<double>& x,
                LpBasis& basis) {
  ClpPtr lp = load_lp(m);
  const int n_count = slot_rows(m);
  std::vector<double> gn_unit;
  const std::vector<double> x0 = as_columns(m, start, &gn_unit);
  for (int c = 0; c + 1 < m.cols; ++c) {
    Clp_setColumnStatus(lp.get(), c,
                        x0[static_cast<std::size_t>(c)] > 0.5 ? kClpBasic : kClpAtLowerBound);
  }
  for (int n = 0; n < n_count; ++n) {
    const int k = start[static_cast<std::size_t>(n)];
    const bool assigned = k >= 0 && m.column(k, n) >= 0;
    Clp_setRowStatus(lp.get(), n, assigned ? kClpAtUpperBound : kClpBasic);
  }
  const int limiting = poorest(gn_unit);
  for (int k = 0; k < m.gns; ++k) {
    Clp_setRowStatus(lp.get(), n_count + k, k == limiting ? kClpAtLowerBound : kClpBasic);
  }
  if (m.energy_row) Clp_setRowStatus(lp.get(), m.rows - 1, kClpBasic);  // its slack
  Clp_setColumnStatus(lp.get(), m.cols - 1, kClpBasic);
  Clp_setColSolution(lp.get(), x0.data());
  Clp_primal(lp.get(), 0);
  if (!Clp_isProvenOptimal(lp.get())) {
    // Not expected (the start is feasible and the LP bounded); a cold start is the fallback.
    ClpPtr cold = load_lp(m);
    Clp_initialSolve(cold.get());
    if (!Clp_isProvenOptimal(cold.get())) {
      throw std::runtime_error("MILP schedule: LP relaxation not solved (Clp status " +
                               std::to_string(Clp_status(cold.get())) + ")");
    }
    lp = std::move(cold);
  }
  const double* sol = Clp_primalColumnSolution(lp.get());
  x.assign(sol, sol + m.cols);
  basis.column.resize(static_cast<std::size_t>(m.cols));
  basis.row.resize(static_cast<std::size_t>(m.rows));
  for (int c = 0; c < m.cols; ++c)
    basis.column[static_cast<std::size_t>(c)] = Clp_getColumnStatus(lp.get(), c);
  for (int r = 0; r < m.rows; ++r)
    basis.row[static_cast<std::size_t>(r)] = Clp_getRowStatus(lp.get(), r);
  return Clp_objectiveValue(lp.get());
}

// Each slot to the GN with the largest LP share (lowest index on ties); slots the LP leaves
// unused stay idle. A vertex has at most about K fractional slots, so little is changed.
std::vector<int> round_lp(const ColumnModel& m, const std::vector<double>& x) {
  std::vector<int> served(static_cast<std::size_t>(slot_rows(m)), -1);
  std::vector<double> share(served.size(), 1e-9);
  for (int c = 0; c + 1 < m.cols; ++c) {
    const auto n = static_cast<std::size_t>(m.col_n[static_cast<std::size_t>(c)]);
    if (x[static_cast<std::size_t>(c)] > share[n]) {
      share[n] = x[static_cast<std::size_t>(c)];
      served[n] = m.col_k[static_cast<std::size_t>(c)];
    }
  }
  return served;
}

struct Heuristic {
  std::vector<int> served_gn;  // the better of the two local-search schedules
  double bound_unit = 0.0;     // LP bound in model units
  LpBasis basis;               // of the LP relaxation at its optimum
};

// Energy of the served (k, n) of a schedule, J.
double schedule_energy_j(const Eigen::MatrixXd& energy_j, const std::vector<int>& served) {
  double e = 0.0;
  for (std::size_t n = 0; n < served.size(); ++n) {
    if (served[n] >= 0) e += energy_j(served[n], static_cast<Eigen::Index>(n));
  }
  return e;
}

// Idles served slots until the schedule's energy fits the budget: each time a slot of the GN
// that keeps the most bits without it (ties: the costlier slot, then the earlier one), so
// the poorest GNs lose last. Slots that cost no energy are never idled.
void fit_energy(const Eigen::MatrixXd& rate_bps, const Terms& terms, std::vector<int>& served) {
  if (terms.energy_j == nullptr) return;
  const Eigen::MatrixXd& e = *terms.energy_j;
  std::vector<double> bits = terms.base_rate;
  for (std::size_t n = 0; n < served.size(); ++n) {
    if (served[n] >= 0) {
      bits[static_cast<std::size_t>(served[n])] +=
          rate_bps(served[n], static_cast<Eigen::Index>(n));
    }
  }
  double used = schedule_energy_j(e, served);
  while (used > terms.budget_j) {
    int pick = -1;
    double pick_left = 0.0;
    for (std::size_t n = 0; n < served.size(); ++n) {
      const int k = served[n];
      if (k < 0) continue;
      const auto ni = static_cast<Eigen::Index>(n);
      if (!(e(k, ni) > 0.0)) continue;
      const double left = bits[static_cast<std::size_t>(k)] - rate_bps(k, ni);
      if (pick < 0 || left > pick_left ||
          (left == pick_left && e(k, ni) > e(served[static_cast<std::size_t>(pick)], pick))) {
        pick = static_cast<int>(n);
        pick_left = left;
      }
    }
    if (pick < 0) return;  // nothing left to idle
    const int k = served[static_cast<std::size_t>(pick)];
    used -= e(k, pick);
    bits[static_cast<std::size_t>(k)] = pick_left;
    served[static_cast<std::size_t>(pick)] = -1;
  }
}

// Steps 1-3 of the pipeline. Never worse than greedy: the local search starts from it and
// does not lower r_min, and the LP-rounded schedule replaces it only if strictly better. With
// an energy row each schedule is repaired (fit_energy) after its local search.
Heuristic run_heuristics(const ColumnModel& m, const Eigen::MatrixXd& rate_bps,
                         const Terms& terms) {
  Heuristic h;
  h.served_gn = greedy_fill(rate_bps, terms.base_rate);
  local_search(rate_bps, terms.base_rate, h.served_gn);
  fit_energy(rate_bps, terms, h.served_gn);
  std::vector<double> x;
  h.bound_unit = solve_lp(m, h.served_gn, x, h.basis);
  std::vector<int> rounded = round_lp(m, x);
  local_search(rate_bps, terms.base_rate, rounded);
  fit_energy(rate_bps, terms, rounded);
  if (min_bits(rate_bps, rounded, terms.base_rate) >
      min_bits(rate_bps, h.served_gn, terms.base_rate)) {
    h.served_gn = std::move(rounded);
  }
  return h;
}

// Totals: delivered bits plus each GN's base (ScheduleTerms).
void set_outcome(ScheduleResult& r, const Eigen::MatrixXd& rate_bps, double slot_s,
                 const Terms& terms) {
  r.gn_bits = delivered_bits(rate_bps, r.served_gn, slot_s);
  for (Eigen::Index k = 0; k < r.gn_bits.size(); ++k) {
    const double b = terms.base_rate[static_cast<std::size_t>(k)];
    if (b > 0.0) r.gn_bits[k] += b * slot_s;
  }
  r.r_min_bits = r.gn_bits.size() > 0 ? r.gn_bits.minCoeff() : 0.0;
  r.gap = r.upper_bound_bits > 0.0 ? (r.upper_bound_bits - r.r_min_bits) / r.upper_bound_bits : 0.0;
}

// With a zero bound every schedule is optimal; no LP or branch and bound needed.
ScheduleResult zero_bound_result(const Eigen::MatrixXd& rate_bps, double slot_s, std::string method,
                                 double upper_bound_bits, const Terms& terms) {
  ScheduleResult r;
  r.method = std::move(method);
  r.status = "optimal";
  r.served_gn = best_gn_per_slot(rate_bps);
  fit_energy(rate_bps, terms, r.served_gn);
  r.upper_bound_bits = upper_bound_bits;
  set_outcome(r, rate_bps, slot_s, terms);
  r.gap = 0.0;
  return r;
}

// CBC from `incumbent`. Returns CBC's schedule (empty if it has none) and sets `status`.
// Branch and bound runs on a CbcModel of its own, not through CBC's C interface: that calls
// the command-line driver (CbcMain1), whose parser keeps global state (CoinReadGetCommand's
// statics: two solves at once mixed up each other's parameters) and installs a SIGINT
// handler. Solves still run one at a time: on the 2-core reference machine, planner threads
// solving at once took 40 % more CPU time in all than the same solves in turn (cause not
// found), and CBC is about a tenth of planning time (docs/PERFORMANCE.md).
std::mutex& cbc_solve_mutex() {
  static std::mutex m;
  return m;
}

std::vector<int> branch_and_bound(const ColumnModel& m, const LpBasis& root,
                                  const std::vector<int>& incumbent, double time_limit_s,
                                  const MilpOptions& options, std::string& status) {
  OsiClpSolverInterface lp;
  lp.messageHandler()->setLogLevel(0);
  lp.loadProblem(m.cols, m.rows, m.start.data(), m.index.data(), m.value.data(), m.col_lb.data(),
                 m.col_ub.data(), m.obj.data(), m.row_lb.data(), m.row_ub.data());
  lp.setObjSense(-1.0);
  // The root LP starts from the relaxation's optimal basis: a few pivots instead of a solve.
  ClpSimplex* clp = lp.getModelPtr();
  for (int c = 0; c < m.cols; ++c) {
    clp->setColumnStatus(c,
                         static_cast<ClpSimplex::Status>(root.column[static_cast<std::size_t>(c)]));
  }
  for (int r = 0; r < m.rows; ++r) {
    clp->setRowStatus(r, static_cast<ClpSimplex::Status>(root.row[static_cast<std::size_t>(r)]));
  }
  lp.setWarmStart(nullptr);  // the basis from the model's statuses
  for (int c = 0; c + 1 < m.cols; ++c) lp.setInteger(c);
  CbcModel mip(lp);
  mip.setLogLevel(0);
  mip.messageHandler()->setLogLevel(0);
  mip.solver()->messageHandler()->setLogLevel(0);
  // Measured on 48 planner instances (K = 10, N = 40..220, spiral/circle/rhombus, before
  // and after SCA steps): with this incumbent, preprocessing, root cuts and CBC's own
  // heuristics (feasibility pump, RINS, ...) cost 10-30x the rest and never improved the
  // schedule within 20 or 200 nodes, so none is added; without strong branching and
  // pseudo-cost trust, nodes are cheap dual re-solves.
  mip.setNumberStrong(0);
  mip.setNumberBeforeTrust(0);
  mip.setUseElapsedTime(true);  // CPU time would count every planner thread
  mip.setMaximumSeconds(std::max(time_limit_s, 0.01));
  mip.setAllowableFractionGap(std::max(options.relative_gap, 0.0));
  if (options.max_nodes > 0) mip.setMaximumNodes(options.max_nodes);
  // The incumbent as a full column vector, r included; CBC checks it before taking it.
  const std::vector<double> start = as_columns(m, incumbent);
  try {
    mip.setBestSolution(start.data(), m.cols, -start.back(), true);
    const std::lock_guard<std::mutex> lock(cbc_solve_mutex());
    mip.initialSolve();
    mip.branchAndBound();
  } catch (const CoinError& e) {  // not a std::exception: callers would not see what failed
    std::string what = "MILP schedule: CBC failed: ";
    what += e.message();
    throw std::runtime_error(what);
  }

  const double* x = mip.bestSolution();
  const bool have_solution = x != nullptr && !mip.isProvenInfeasible();
  if (mip.isProvenOptimal() && have_solution) {
    status = "optimal";
  } else if (mip.isSecondsLimitReached()) {
    status = "time-limit";
  } else if (mip.isNodeLimitReached()) {
    status = "node-limit";
  } else {
    status = have_solution ? "feasible" : "no-incumbent";
  }
  std::vector<int> served;
  if (have_solution) {
    served.assign(static_cast<std::size_t>(slot_rows(m)), -1);
    for (int c = 0; c + 1 < m.cols; ++c) {
      if (x[c] > 0.5) {
        served[static_cast<std::size_t>(m.col_n[static_cast<std::size_t>(c)])] =
            m.col_k[static_cast<std::size_t>(c)];
      }
    }
  }
  return served;
}

}  // namespace

namespace {

Terms no_terms(const Eigen::MatrixXd& rate_bps) {
  Terms t;
  t.base_rate.assign(static_cast<std::size_t>(rate_bps.rows()), 0.0);
  return t;
}

ScheduleResult solve_milp(const Eigen::MatrixXd& rate_bps, double slot_s,
                          const MilpOptions& options, const Terms& terms) {
  const auto started = std::chrono::steady_clock::now();
  if (some_gn_unservable(rate_bps, terms.base_rate)) {
    return zero_bound_result(rate_bps, slot_s, "milp", 0.0, terms);
  }
  const ColumnModel m = build(rate_bps, slot_s, terms);
  Heuristic h = run_heuristics(m, rate_bps, terms);
  const double upper_bound_bits = std::max(h.bound_unit, 0.0) * kBitsPerUnit;
  // Rates too small for the model's scale: treat as the zero bound, as CBC would see it.
  if (!(h.bound_unit > 1e-12)) {
    return zero_bound_result(rate_bps, slot_s, "milp", upper_bound_bits, terms);
  }

  ScheduleResult r;
  r.method = "milp";
  r.upper_bound_bits = upper_bound_bits;
  r.served_gn = std::move(h.served_gn);
  set_outcome(r, rate_bps, slot_s, terms);
  if (r.gap <= std::max(options.relative_gap, 0.0)) {
    r.status = "optimal-within-gap";
    return r;
  }

  const double spent_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::vector<int> cbc =
      branch_and_bound(m, h.basis, r.served_gn, options.time_limit_s - spent_s, options, r.status);
  double cbc_bits = -1.0;
  if (!cbc.empty()) {
    ScheduleResult c;
    c.served_gn = cbc;
    set_outcome(c, rate_bps, slot_s, terms);
    cbc_bits = c.r_min_bits;
  }
  if (cbc_bits > r.r_min_bits) {
    r.served_gn = std::move(cbc);
    set_outcome(r, rate_bps, slot_s, terms);
  } else if (cbc_bits < r.r_min_bits) {
    // CBC stopped without taking the start (a time limit before its root, say).
    r.status += "+heuristic";
  }
  return r;
}

}  // namespace

ScheduleResult greedy_schedule(const Eigen::MatrixXd& rate_bps, double slot_s) {
  const Terms terms = no_terms(rate_bps);
  ScheduleResult r;
  r.method = "greedy";
  r.status = "feasible";
  r.served_gn = greedy_fill(rate_bps, terms.base_rate);
  set_outcome(r, rate_bps, slot_s, terms);
  return r;
}

ScheduleResult lp_rounding_schedule(const Eigen::MatrixXd& rate_bps, double slot_s) {
  const Terms terms = no_terms(rate_bps);
  if (some_gn_unservable(rate_bps, terms.base_rate)) {
    return zero_bound_result(rate_bps, slot_s, "lp-rounding", 0.0, terms);
  }
  const ColumnModel m = build(rate_bps, slot_s, terms);
  Heuristic h = run_heuristics(m, rate_bps, terms);
  ScheduleResult r;
  r.method = "lp-rounding";
  r.status = "feasible";
  r.served_gn = std::move(h.served_gn);
  r.upper_bound_bits = std::max(h.bound_unit, 0.0) * kBitsPerUnit;
  set_outcome(r, rate_bps, slot_s, terms);
  return r;
}

ScheduleResult optimal_schedule_milp(const Eigen::MatrixXd& rate_bps, double slot_s,
                                     const MilpOptions& options) {
  return solve_milp(rate_bps, slot_s, options, no_terms(rate_bps));
}

ScheduleResult optimal_schedule_milp(const Eigen::MatrixXd& rate_bps, double slot_s,
                                     const MilpOptions& options, const ScheduleTerms& terms) {
  const Eigen::Index k_count = rate_bps.rows();
  if (terms.base_bits.size() != 0 && terms.base_bits.size() != k_count) {
    throw std::invalid_argument("schedule terms: expected base bits for every GN");
  }
  if (terms.base_bits.size() != 0 &&
      !(terms.base_bits.allFinite() && (terms.base_bits.array() >= 0.0).all())) {
    throw std::invalid_argument("schedule terms: expected finite base bits >= 0");
  }
  const bool energy = terms.energy_j.size() != 0;
  if (energy && (terms.energy_j.rows() != k_count || terms.energy_j.cols() != rate_bps.cols())) {
    throw std::invalid_argument("schedule terms: expected a K x N slot energy table");
  }
  if (energy && !(terms.energy_j.allFinite() && (terms.energy_j.array() >= 0.0).all() &&
                  std::isfinite(terms.energy_budget_j) && terms.energy_budget_j >= 0.0)) {
    throw std::invalid_argument("schedule terms: expected finite energies and budget >= 0");
  }
  Terms t = no_terms(rate_bps);
  for (Eigen::Index k = 0; k < terms.base_bits.size(); ++k) {
    t.base_rate[static_cast<std::size_t>(k)] = terms.base_bits[k] / slot_s;
  }
  // The energy row only where it can bind: no slot's costliest GN together exceed the budget.
  if (energy) {
    double worst_j = 0.0;
    for (Eigen::Index n = 0; n < terms.energy_j.cols(); ++n)
      worst_j += terms.energy_j.col(n).maxCoeff();
    if (worst_j > terms.energy_budget_j) {
      t.energy_j = &terms.energy_j;
      t.budget_j = terms.energy_budget_j;
    }
  }
  return solve_milp(rate_bps, slot_s, options, t);
}

}  // namespace skyrelay::planner
