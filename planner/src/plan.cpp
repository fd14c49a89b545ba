#include "skyrelay/planner/plan.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "detail.hpp"
#include "skyrelay/planner/schedule.hpp"
#include "skyrelay/planner/trajectory.hpp"

namespace skyrelay::planner {

std::string to_string(Algorithm a) {
  return std::string(name_of(kAlgorithmNames, a));
}
std::string to_string(ScheduleKind s) {
  return std::string(name_of(kScheduleNames, s));
}
std::string to_string(Init i) {
  return std::string(name_of(kInitNames, i));
}
std::string to_string(NSearch s) {
  return std::string(name_of(kNSearchNames, s));
}

Eigen::Matrix3d steady_R_world_body(const SteadyTilt& tilt, const Eigen::Vector3d& v_world_mps) {
  const Eigen::Vector3d v_rel = v_world_mps - tilt.wind_world_mps;
  const Eigen::Vector3d drag_n =
      -0.5 * tilt.air_density_kgpm3 * tilt.drag_area_m2 * v_rel.norm() * v_rel;
  const Eigen::Vector3d thrust =
      tilt.mass_kg * tilt.gravity_mps2 * Eigen::Vector3d::UnitZ() - drag_n;
  const Eigen::Vector3d z = thrust.normalized();
  // Yaw 0: body x in the plane of world x and z_body.
  const Eigen::Vector3d y = z.cross(Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

radio::Pose nominal_pose(const Problem& problem, const std::vector<Eigen::Vector3d>& q_world_m,
                         std::size_t n) {
  radio::Pose pose{q_world_m[n], Eigen::Matrix3d::Identity()};
  if (problem.tilt.enabled) {
    const Eigen::Vector3d& from = q_world_m[n == 0 ? q_world_m.size() - 1 : n - 1];
    pose.R_world_body =
        steady_R_world_body(problem.tilt, (q_world_m[n] - from) / problem.power.slot_s);
  }
  return pose;
}

radio::LinkSample planned_link(const Problem& problem, std::size_t k,
                               const std::vector<Eigen::Vector3d>& q_world_m, std::size_t n) {
  if (!problem.tilt.enabled) {
    return radio::evaluate(problem.link, problem.gn_world_m[k], q_world_m[n], problem.bs_world_m);
  }
  const radio::Pose pose = nominal_pose(problem, q_world_m, n);
  return radio::evaluate_oriented(problem.link, problem.oriented, problem.gn_world_m[k], pose,
                                  problem.bs_world_m, pose, radio::HopGains{});
}

void link_tables(const Problem& problem, const std::vector<Eigen::Vector3d>& q_world_m,
                 Eigen::MatrixXd& rate_bps, Eigen::MatrixXd& relay_power_w, Eigen::MatrixXd* snr) {
  const auto k_count = static_cast<Eigen::Index>(problem.gn_world_m.size());
  const auto n_count = static_cast<Eigen::Index>(q_world_m.size());
  rate_bps.resize(k_count, n_count);
  relay_power_w.resize(k_count, n_count);
  if (snr) snr->resize(k_count, n_count);
  for (Eigen::Index n = 0; n < n_count; ++n) {
    // A waypoint equal to the previous one (hovering, holds) has the same links: copy them
    // (with the steady tilt, only if the slot before was a hover too).
    if (n > 0 &&
        q_world_m[static_cast<std::size_t>(n)] == q_world_m[static_cast<std::size_t>(n - 1)] &&
        (!problem.tilt.enabled ||
         q_world_m[static_cast<std::size_t>(n - 1)] ==
             q_world_m[n == 1 ? q_world_m.size() - 1 : static_cast<std::size_t>(n - 2)])) {
      rate_bps.col(n) = rate_bps.col(n - 1);
      relay_power_w.col(n) = relay_power_w.col(n - 1);
      if (snr) snr->col(n) = snr->col(n - 1);
      continue;
    }
    for (Eigen::Index k = 0; k < k_count; ++k) {
      const radio::LinkSample s = planned_link(problem, static_cast<std::size_t>(k), q_world_m,
                                               static_cast<std::size_t>(n));
      rate_bps(k, n) = s.rate_bps;
      relay_power_w(k, n) = s.relay_power_w;
      if (snr) (*snr)(k, n) = s.snr;
    }
  }
}

void evaluate_plan(const Problem& problem, Plan& plan) {
  const std::size_t n_count = plan.position_m.size();
  const auto k_count = static_cast<Eigen::Index>(problem.gn_world_m.size());
  plan.slot_speed_mps = slot_speeds_mps(plan.position_m, plan.slot_s);
  // The kinematic and physics thrust need each slot's acceleration; the other models price a
  // slot at its average speed, over plan.slot_s.
  const bool per_slot = problem.power.model == PowerModelKind::kinematic ||
                        problem.power.model == PowerModelKind::physics;
  const std::vector<double> kinematic_thrust_w =
      per_slot ? slot_thrust_powers_w(problem.power, problem.power.model, plan.position_m)
               : std::vector<double>{};
  plan.slot_relay_power_w.assign(n_count, 0.0);
  plan.slot_snr.assign(n_count, 0.0);
  plan.slot_rate_bps.assign(n_count, 0.0);
  plan.slot_power_w.assign(n_count, 0.0);
  plan.gn_bits = Eigen::VectorXd::Zero(k_count);
  double energy_j = 0.0;
  radio::LinkSample s;
  int last_k = -1;
  for (std::size_t n = 0; n < n_count; ++n) {
    const int k = plan.served_gn[n];
    if (k >= 0) {
      // Same GN from the same waypoint as the previous slot (hovering): same link.
      if (k != last_k || n == 0 || plan.position_m[n] != plan.position_m[n - 1] ||
          problem.tilt.enabled) {
        s = planned_link(problem, static_cast<std::size_t>(k), plan.position_m, n);
      }
      plan.slot_relay_power_w[n] = s.relay_power_w;
      plan.slot_snr[n] = s.snr;
      plan.slot_rate_bps[n] = s.rate_bps;
      plan.gn_bits[k] += s.rate_bps * plan.slot_s;
    }
    last_k = k;
    const double thrust_w =
        per_slot ? kinematic_thrust_w[n]
                 : propulsion_power_w(problem.power, problem.power.model, plan.slot_speed_mps[n]);
    plan.slot_power_w[n] =
        slot_power_from_thrust_w(problem.power, thrust_w, plan.slot_relay_power_w[n]);
    energy_j += plan.slot_power_w[n] * plan.slot_s;
  }
  PlanSummary& sum = plan.summary;
  sum.slots = static_cast<int>(n_count);
  sum.energy_j = energy_j;
  sum.r_min_bits = k_count > 0 ? plan.gn_bits.minCoeff() : 0.0;
  sum.outage_gns.clear();
  for (Eigen::Index k = 0; k < k_count; ++k) {
    if (!(plan.gn_bits[k] > 0.0)) sum.outage_gns.push_back(static_cast<int>(k));
  }
}

std::vector<PlanViolation> check_plan(const Problem& problem, const Plan& plan,
                                      std::size_t max_reported) {
  std::vector<PlanViolation> out;
  std::map<PlanLimit, std::size_t> count;
  auto add = [&](PlanLimit limit, int slot, double value, double bound, const std::string& what,
                 const std::string& unit) {
    if (count[limit]++ >= max_reported) return;
    std::ostringstream m;
    m.precision(4);
    if (slot >= 0) m << "slot " << slot << ": ";
    m << what << " " << value << " " << unit << " above " << bound << " " << unit << " by "
      << value - bound << " " << unit;
    out.push_back({limit, slot, value, bound, m.str()});
  };
  const std::size_t n_count = plan.position_m.size();
  const std::size_t k_count = problem.gn_world_m.size();
  if (n_count == 0 || plan.served_gn.size() != n_count || !(plan.slot_s > 0.0)) {
    out.push_back({PlanLimit::finite, -1, double(n_count), 0.0,
                   "expected N >= 1 waypoints, one schedule entry each and a slot length > 0"});
    return out;
  }
  for (std::size_t n = 0; n < n_count; ++n) {
    const int k = plan.served_gn[n];
    if (!plan.position_m[n].allFinite() || k < -1 || k >= static_cast<int>(k_count)) {
      if (count[PlanLimit::finite]++ < max_reported) {
        out.push_back({PlanLimit::finite, static_cast<int>(n), 0.0, 0.0,
                       "slot " + std::to_string(n) +
                           ": expected a finite waypoint served by a GN in [-1, " +
                           std::to_string(k_count) + ")"});
      }
    }
  }
  if (!out.empty()) return out;  // nothing else can be judged on non-finite input
  const PowerParams& pw = problem.power;
  const double closure_m = (plan.position_m.front() - plan.position_m.back()).norm();
  if (closure_m > 1e-6) {
    add(PlanLimit::closure, static_cast<int>(n_count) - 1, closure_m, 0.0,
        "distance from the first waypoint (the flight ends where it starts, C1)", "m");
  }
  const std::vector<double> v = slot_speeds_mps(plan.position_m, plan.slot_s);
  for (std::size_t n = 0; n < v.size(); ++n) {
    if (v[n] > pw.max_speed_mps * (1.0 + 1e-9)) {
      add(PlanLimit::speed, static_cast<int>(n), v[n], pw.max_speed_mps, "speed", "m/s");
    }
  }
  if (pw.max_accel_mps2 < 1e300) {
    const std::vector<double> a = slot_accelerations_mps2(plan.position_m, plan.slot_s);
    for (std::size_t n = 0; n < a.size(); ++n) {
      if (a[n] > pw.max_accel_mps2 * (1.0 + 1e-6)) {
        add(PlanLimit::acceleration, static_cast<int>(n), a[n], pw.max_accel_mps2, "acceleration",
            "m/s^2");
      }
    }
  }
  const double half = 0.5 * problem.area_side_m;
  for (std::size_t n = 0; n < n_count; ++n) {
    const double out_m = plan.position_m[n].head<2>().cwiseAbs().maxCoeff();
    if (out_m > half + 1e-6) {
      add(PlanLimit::area, static_cast<int>(n), out_m, half, "distance from the area's centre line",
          "m");
    }
    const double dz = std::abs(plan.position_m[n].z() - problem.altitude_m);
    if (dz > 1e-6 * std::max(1.0, problem.altitude_m)) {
      add(PlanLimit::altitude, static_cast<int>(n), dz, 0.0,
          "distance from the flight altitude " + std::to_string(problem.altitude_m) + " m", "m");
    }
  }
  Plan priced = plan;
  evaluate_plan(problem, priced);
  if (priced.summary.energy_j > pw.battery_j) {
    // The first slot at which the running total passes the budget.
    double e_j = 0.0;
    int at = static_cast<int>(n_count) - 1;
    for (std::size_t n = 0; n < n_count; ++n) {
      e_j += priced.slot_power_w[n] * priced.slot_s;
      if (e_j > pw.battery_j) {
        at = static_cast<int>(n);
        break;
      }
    }
    add(PlanLimit::energy, at, priced.summary.energy_j, pw.battery_j,
        "energy (runs past the usable budget from this slot on)", "J");
  }
  return out;
}

namespace detail {

void schedule_plan(const Problem& problem, Plan& plan, ScheduleKind kind, const MilpOptions& milp) {
  Eigen::MatrixXd rate, relay;
  link_tables(problem, plan.position_m, rate, relay);
  const ScheduleResult sched =
      kind == ScheduleKind::benchmark
          ? benchmark_schedule(plan.position_m, problem.gn_world_m, rate, plan.slot_s)
          : optimal_schedule(rate, plan.slot_s, milp);
  plan.served_gn = sched.served_gn;
  plan.summary.schedule_status = sched.status;
  plan.summary.schedule_bound_bits = sched.upper_bound_bits;
  evaluate_plan(problem, plan);
}

}  // namespace detail

namespace {

// Hover above the BS for as many slots as the battery allows (the trajectory that
// Remark 2 shows optimal for the RIS). N is the largest count whose planned energy,
// with the per-slot FDR relay power of the chosen schedule, fits the battery (C4).
Plan plan_hover(const Problem& problem, const PlannerOptions& options) {
  const PowerParams& pw = problem.power;
  const Eigen::Vector3d q_hover(problem.bs_world_m.x(), problem.bs_world_m.y(), problem.altitude_m);
  int slots = max_slots(pw, 0.0);
  if (slots < 1) {
    std::ostringstream msg;
    msg << "battery of " << pw.battery_j / 3600.0 << " Wh cannot power one slot of " << pw.slot_s
        << " s: hovering needs " << slot_power_w(pw, 0.0, 0.0) << " W";
    throw PlanError(msg.str());
  }
  Plan plan;
  plan.slot_s = pw.slot_s;
  for (; slots >= 1; --slots) {
    throw_if_cancelled(options.cancel);
    plan.position_m.assign(static_cast<std::size_t>(slots), q_hover);
    detail::schedule_plan(problem, plan, options.schedule, options.milp);
    if (plan.summary.energy_j <= pw.battery_j) break;
  }
  plan.summary.termination = "hover: largest N within the battery";
  return plan;
}

}  // namespace

Plan make_plan(const Problem& problem, const PlannerOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (problem.gn_world_m.empty()) throw PlanError("no ground nodes to serve");
  detail::planner_threads(options);  // validated before any work
  Plan plan;
  switch (options.algorithm) {
    case Algorithm::hover:
      plan = plan_hover(problem, options);
      plan.summary.init = "hover";
      break;
    case Algorithm::circle:
      plan = detail::plan_benchmark(problem, options, static_cast<int>(Shape::circle));
      break;
    case Algorithm::rhombus:
      plan = detail::plan_benchmark(problem, options, static_cast<int>(Shape::rhombus));
      break;
    case Algorithm::spiral:
      plan = detail::plan_benchmark(problem, options, static_cast<int>(Shape::spiral));
      break;
    case Algorithm::alg1:
      plan = detail::plan_alg1(problem, options);
      break;
  }
  PlanSummary& sum = plan.summary;
  sum.algorithm = to_string(options.algorithm);
  sum.schedule = to_string(options.schedule);
  sum.min_slots = min_slots(problem.power, problem.link.fdr.relay_max_power_w *
                                               (problem.link.payload == radio::Payload::fdr));
  sum.max_slots = max_slots(problem.power, 0.0);
  sum.schedule_gap = sum.schedule_bound_bits > 0.0
                         ? (sum.schedule_bound_bits - sum.r_min_bits) / sum.schedule_bound_bits
                         : 0.0;
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return plan;
}

}  // namespace skyrelay::planner
