#include "skyrelay/planner/schedule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace skyrelay::planner {
namespace {

void finish(ScheduleResult& r, const Eigen::MatrixXd& rate_bps, double slot_s) {
  r.gn_bits = delivered_bits(rate_bps, r.served_gn, slot_s);
  r.r_min_bits = r.gn_bits.size() > 0 ? r.gn_bits.minCoeff() : 0.0;
  r.gap = r.upper_bound_bits > 0.0 ? (r.upper_bound_bits - r.r_min_bits) / r.upper_bound_bits : 0.0;
}

// LP relaxation of PA.2 with rates constant in time: fractional slots n_k with
// n_k R_k = t and sum n_k = N give t = N / sum(1/R_k) (0 if any R_k = 0).
double constant_rate_bound(const Eigen::VectorXd& rate_bps, int slots, double slot_s) {
  double inv_sum = 0.0;
  for (Eigen::Index k = 0; k < rate_bps.size(); ++k) {
    if (!(rate_bps[k] > 0.0)) return 0.0;
    inv_sum += 1.0 / rate_bps[k];
  }
  return inv_sum > 0.0 ? slots * slot_s / inv_sum : 0.0;
}

}  // namespace

Eigen::VectorXd delivered_bits(const Eigen::MatrixXd& rate_bps, const std::vector<int>& served_gn,
                               double slot_s) {
  Eigen::VectorXd bits = Eigen::VectorXd::Zero(rate_bps.rows());
  for (std::size_t n = 0; n < served_gn.size(); ++n) {
    const int k = served_gn[n];
    if (k >= 0) bits[k] += rate_bps(k, static_cast<Eigen::Index>(n)) * slot_s;
  }
  return bits;
}

bool rates_constant_in_time(const Eigen::MatrixXd& rate_bps) {
  for (Eigen::Index k = 0; k < rate_bps.rows(); ++k) {
    const double ref = rate_bps(k, 0);
    for (Eigen::Index n = 1; n < rate_bps.cols(); ++n) {
      if (std::abs(rate_bps(k, n) - ref) > 1e-12 * std::max(1.0, std::abs(ref))) return false;
    }
  }
  return true;
}

ScheduleResult benchmark_schedule(const std::vector<Eigen::Vector3d>& q_world_m,
                                  const std::vector<Eigen::Vector3d>& gn_world_m,
                                  const Eigen::MatrixXd& rate_bps, double slot_s) {
  const int slots = static_cast<int>(q_world_m.size());
  const int k_count = static_cast<int>(gn_world_m.size());
  ScheduleResult r;
  r.method = "benchmark";
  r.status = "feasible";
  r.served_gn.assign(static_cast<std::size_t>(slots), -1);
  const int per_gn = k_count > 0 ? slots / k_count : 0;
  std::vector<bool> done(static_cast<std::size_t>(k_count), false);
  int n = 0;
  for (int block = 0; block < k_count && per_gn > 0; ++block) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int k = 0; k < k_count; ++k) {
      if (done[static_cast<std::size_t>(k)]) continue;
      const double d =
          (gn_world_m[static_cast<std::size_t>(k)] - q_world_m[static_cast<std::size_t>(n)]).norm();
      if (d < best_d) best_d = d, best = k;
    }
    done[static_cast<std::size_t>(best)] = true;
    for (int i = 0; i < per_gn; ++i) r.served_gn[static_cast<std::size_t>(n++)] = best;
  }
  // The bound reported beside a benchmark is that of the optimal schedule's LP over the
  // same rates, so the benchmark's distance from optimal is visible.
  if (rates_constant_in_time(rate_bps)) {
    r.upper_bound_bits = constant_rate_bound(rate_bps.col(0), slots, slot_s);
  }
  finish(r, rate_bps, slot_s);
  return r;
}

ScheduleResult optimal_schedule_constant_rate(const Eigen::VectorXd& rate_bps_per_gn, int slots,
                                              double slot_s) {
  const int k_count = static_cast<int>(rate_bps_per_gn.size());
  ScheduleResult r;
  r.method = "exact-constant-rate";
  r.status = "optimal";
  std::vector<int> count(static_cast<std::size_t>(k_count), 0);
  std::vector<double> bits(static_cast<std::size_t>(k_count), 0.0);
  for (int n = 0; n < slots && k_count > 0; ++n) {
    // Give the slot to the GN with the fewest bits; ties go to the better link,
    // then to the lower index, so the result is deterministic.
    // A GN in outage (rate 0) gets nothing: its slots could not raise r_min above 0.
    int best = -1;
    for (int k = 0; k < k_count; ++k) {
      if (!(rate_bps_per_gn[k] > 0.0)) continue;
      const auto ku = static_cast<std::size_t>(k);
      if (best < 0 || bits[ku] < bits[static_cast<std::size_t>(best)] ||
          (bits[ku] == bits[static_cast<std::size_t>(best)] &&
           rate_bps_per_gn[k] > rate_bps_per_gn[best])) {
        best = k;
      }
    }
    if (best < 0) break;
    ++count[static_cast<std::size_t>(best)];
    bits[static_cast<std::size_t>(best)] += rate_bps_per_gn[best] * slot_s;
  }
  std::vector<int> order(static_cast<std::size_t>(k_count));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return rate_bps_per_gn[a] > rate_bps_per_gn[b]; });
  r.served_gn.reserve(static_cast<std::size_t>(slots));
  for (int k : order)
    r.served_gn.insert(r.served_gn.end(),
                       static_cast<std::size_t>(count[static_cast<std::size_t>(k)]), k);
  r.served_gn.resize(static_cast<std::size_t>(slots), -1);
  r.upper_bound_bits = constant_rate_bound(rate_bps_per_gn, slots, slot_s);
  Eigen::MatrixXd rates = rate_bps_per_gn.replicate(1, std::max(slots, 1));
  finish(r, rates, slot_s);
  return r;
}

ScheduleResult optimal_schedule(const Eigen::MatrixXd& rate_bps, double slot_s,
                                const MilpOptions& options) {
  if (rate_bps.cols() == 0 || rates_constant_in_time(rate_bps)) {
    const Eigen::VectorXd per_gn = rate_bps.cols() > 0 ? Eigen::VectorXd(rate_bps.col(0))
                                                       : Eigen::VectorXd::Zero(rate_bps.rows());
    return optimal_schedule_constant_rate(per_gn, static_cast<int>(rate_bps.cols()), slot_s);
  }
  return optimal_schedule_milp(rate_bps, slot_s, options);
}

}  // namespace skyrelay::planner
