// In-flight re-scheduling: the rules are stated in replan.hpp.

#include "skyrelay/planner/replan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "skyrelay/planner/power.hpp"

namespace skyrelay::planner {
namespace {

// Energy of slots n0..N-1 of q with the FDR transmitting at relay_w in every slot, J.
double remaining_energy_j(const Problem& problem, const std::vector<Eigen::Vector3d>& q,
                          std::size_t n0, double relay_w) {
  const PowerParams& pw = problem.power;
  const std::vector<double> thrust_w = slot_thrust_powers_w(pw, pw.model, q);
  double e_j = 0.0;
  for (std::size_t n = n0; n < q.size(); ++n) {
    e_j += slot_power_from_thrust_w(pw, thrust_w[n], relay_w) * pw.slot_s;
  }
  return e_j;
}

// Slots n0..N-1 of q pulled toward c with the ramp sigma_n = max(s, 1 - (n - n0 + 1) / M).
std::vector<Eigen::Vector3d> pulled(const std::vector<Eigen::Vector3d>& q, std::size_t n0,
                                    const Eigen::Vector3d& c, double s, int ramp) {
  std::vector<Eigen::Vector3d> out = q;
  for (std::size_t n = n0; n < q.size(); ++n) {
    const double sigma =
        std::max(s, 1.0 - static_cast<double>(n - n0 + 1) / static_cast<double>(ramp));
    out[n] = c + sigma * (q[n] - c);
  }
  return out;
}

// The shortest ramp whose slots stay within max(v_max, their speed before); the gentlest
// (N - n0) when none does.
int ramp_for(const Problem& problem, const std::vector<Eigen::Vector3d>& q, std::size_t n0,
             const Eigen::Vector3d& c, double s) {
  const int longest = static_cast<int>(q.size() - n0);
  const std::vector<double> before = slot_speeds_mps(q, problem.power.slot_s);
  for (int m = 1; m < longest; ++m) {
    const std::vector<double> v = slot_speeds_mps(pulled(q, n0, c, s, m), problem.power.slot_s);
    bool ok = true;
    for (std::size_t n = n0; n < q.size() && ok; ++n) {
      ok = v[n] <= std::max(problem.power.max_speed_mps, before[n]) * (1.0 + 1e-12);
    }
    if (ok) return m;
  }
  return longest;
}

// min_k (b_k + bits of k in slots n0..N-1 of plan).
double total_r_min_bits(const Plan& plan, std::size_t n0, const Eigen::VectorXd& base) {
  Eigen::VectorXd bits = base;
  for (std::size_t n = n0; n < plan.served_gn.size(); ++n) {
    if (plan.served_gn[n] >= 0) bits[plan.served_gn[n]] += plan.slot_rate_bps[n] * plan.slot_s;
  }
  return bits.size() > 0 ? bits.minCoeff() : 0.0;
}

double slots_energy_j(const Plan& plan, std::size_t n0) {
  double e_j = 0.0;
  for (std::size_t n = n0; n < plan.slot_power_w.size(); ++n)
    e_j += plan.slot_power_w[n] * plan.slot_s;
  return e_j;
}

}  // namespace

ReplanResult replan(const Problem& problem, const Plan& current, const FlightProgress& progress,
                    const ReplanOptions& options) {
  const std::size_t n_count = current.position_m.size();
  const auto k_count = static_cast<Eigen::Index>(problem.gn_world_m.size());
  if (progress.first_slot < 1 || static_cast<std::size_t>(progress.first_slot) >= n_count) {
    std::string msg = "replan: expected a first slot in [1, ";
    msg += std::to_string(n_count);
    msg += "), got ";
    msg += std::to_string(progress.first_slot);
    throw std::invalid_argument(msg);
  }
  if (progress.delivered_bits.size() != k_count || !progress.delivered_bits.allFinite() ||
      !(progress.delivered_bits.array() >= 0.0).all()) {
    throw std::invalid_argument("replan: expected finite delivered bits >= 0 for every GN");
  }
  if (!std::isfinite(progress.energy_left_j)) {
    throw std::invalid_argument("replan: expected a finite energy left");
  }
  if (current.served_gn.size() != n_count || current.slot_power_w.size() != n_count ||
      current.slot_rate_bps.size() != n_count) {
    throw std::invalid_argument("replan: expected an evaluated plan (evaluate_plan)");
  }
  const auto n0 = static_cast<std::size_t>(progress.first_slot);
  const double energy_left_j = std::max(progress.energy_left_j, 0.0);
  const PowerParams& pw = problem.power;
  const bool fdr = problem.link.payload == radio::Payload::fdr;
  const double relay_bound_w = fdr ? problem.link.fdr.relay_max_power_w : 0.0;

  ReplanResult out;
  out.stale_r_min_bits = total_r_min_bits(current, n0, progress.delivered_bits);
  out.stale_remaining_energy_j = slots_energy_j(current, n0);

  // 1. Pull toward the BS when the battery runs ahead of plan.
  std::vector<Eigen::Vector3d> q = current.position_m;
  if (energy_left_j < out.stale_remaining_energy_j) {
    const Eigen::Vector3d c(problem.bs_world_m.x(), problem.bs_world_m.y(), problem.altitude_m);
    const double target_j = energy_left_j - std::max(options.energy_margin, 0.0) *
                                                (out.stale_remaining_energy_j - energy_left_j);
    auto energy_at = [&](double s) {
      const int m = ramp_for(problem, current.position_m, n0, c, s);
      return remaining_energy_j(problem, pulled(current.position_m, n0, c, s, m), n0,
                                relay_bound_w);
    };
    auto fits = [&](double s) { return energy_at(s) <= target_j; };
    // The energy need not fall with the scale: under the vehicle's own power (physics) moving at
    // a moderate speed costs less than hovering, so the path above the BS (s = 0) can be the
    // dearest. Scan the scales from 1 down for the largest that fits, then bisect up to the next
    // grid point; if none fits, the cheapest scale of the grid (the paper's model: s = 0).
    constexpr int kGrid = 64;
    double lo = -1.0, hi = 1.0, cheapest = 0.0, cheapest_j = 1e300;
    for (int g = kGrid; g >= 0; --g) {
      const double sg = static_cast<double>(g) / kGrid;
      const double e = energy_at(sg);
      if (e < cheapest_j) cheapest_j = e, cheapest = sg;
      if (e <= target_j) {
        lo = sg;
        break;
      }
      hi = sg;
    }
    if (lo >= 0.0) {
      for (int it = 0; it < 60 && hi - lo > 1e-6; ++it) {
        const double mid = 0.5 * (lo + hi);
        (fits(mid) ? lo : hi) = mid;
      }
    } else {
      lo = cheapest;
    }
    out.scale = lo;
    out.ramp_slots = ramp_for(problem, current.position_m, n0, c, lo);
    q = pulled(current.position_m, n0, c, lo, out.ramp_slots);
  }

  // 2. PA.2 over slots n0..N-1 with the bits so far and the relay energy budget.
  Eigen::MatrixXd rate, relay;
  link_tables(problem, q, rate, relay);
  const auto rest = static_cast<Eigen::Index>(n_count - n0);
  const Eigen::MatrixXd rate_rest = rate.rightCols(rest);
  ScheduleTerms terms;
  terms.base_bits = progress.delivered_bits;
  if (fdr && pw.relay_power_factor > 0.0) {
    terms.energy_j = relay.rightCols(rest) * (pw.relay_power_factor * pw.slot_s);
    // All of E_left: on plan the stale schedule must still fit.
    terms.energy_budget_j = std::max(0.0, energy_left_j - remaining_energy_j(problem, q, n0, 0.0));
  }
  const ScheduleResult sched = optimal_schedule_milp(rate_rest, pw.slot_s, options.milp, terms);

  // The stale schedule on the same trajectory, a GN without a usable link there left idle.
  std::vector<int> stale(current.served_gn.begin() + static_cast<std::ptrdiff_t>(n0),
                         current.served_gn.end());
  Eigen::VectorXd stale_bits = progress.delivered_bits;
  double stale_energy_j = 0.0;
  for (Eigen::Index j = 0; j < rest; ++j) {
    int& k = stale[static_cast<std::size_t>(j)];
    if (k >= 0 && !(rate_rest(k, j) > 0.0)) k = -1;
    if (k < 0) continue;
    stale_bits[k] += rate_rest(k, j) * pw.slot_s;
    if (terms.energy_j.size() != 0) stale_energy_j += terms.energy_j(k, j);
  }
  const double stale_min = k_count > 0 ? stale_bits.minCoeff() : 0.0;
  const bool keep_stale = stale_min >= sched.r_min_bits &&
                          (terms.energy_j.size() == 0 || stale_energy_j <= terms.energy_budget_j);

  Plan& plan = out.plan;
  plan = current;
  plan.position_m = q;
  std::copy(keep_stale ? stale.begin() : sched.served_gn.begin(),
            keep_stale ? stale.end() : sched.served_gn.end(),
            plan.served_gn.begin() + static_cast<std::ptrdiff_t>(n0));
  evaluate_plan(problem, plan);
  // The flown slots stay as they were priced (the kinematic model's slot n0-1 looks ahead).
  for (std::size_t n = 0; n < n0; ++n) {
    plan.slot_speed_mps[n] = current.slot_speed_mps[n];
    plan.slot_relay_power_w[n] = current.slot_relay_power_w[n];
    plan.slot_snr[n] = current.slot_snr[n];
    plan.slot_rate_bps[n] = current.slot_rate_bps[n];
    plan.slot_power_w[n] = current.slot_power_w[n];
  }
  plan.gn_bits = Eigen::VectorXd::Zero(k_count);
  for (std::size_t n = 0; n < n_count; ++n) {
    if (plan.served_gn[n] >= 0)
      plan.gn_bits[plan.served_gn[n]] += plan.slot_rate_bps[n] * plan.slot_s;
  }
  PlanSummary& sum = plan.summary;
  sum.energy_j = slots_energy_j(plan, 0);
  sum.r_min_bits = k_count > 0 ? plan.gn_bits.minCoeff() : 0.0;
  sum.outage_gns.clear();
  for (Eigen::Index k = 0; k < k_count; ++k) {
    if (!(plan.gn_bits[k] > 0.0)) sum.outage_gns.push_back(static_cast<int>(k));
  }
  out.r_min_bits = total_r_min_bits(plan, n0, progress.delivered_bits);
  out.remaining_energy_j = slots_energy_j(plan, n0);
  out.schedule_status = keep_stale ? "stale" : sched.status;
  return out;
}

}  // namespace skyrelay::planner
