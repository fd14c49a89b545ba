#include "skyrelay/cosim/session.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "run_loop.hpp"
#include "session_engine.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/planner/power.hpp"
#include "skyrelay/scenarios/model.hpp"

namespace skyrelay::cosim {

struct FlightSession::Impl {
  scenarios::Scenario scenario;
  planner::Problem problem;
  Eigen::Vector3d start;
  RunRecord record;
  std::unique_ptr<detail::SessionEngine> engine;
  std::unique_ptr<detail::RunLoop> loop;
  bool depleted = false;  // kinematic playback reached the battery
  bool finished = false;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();

  Impl(const scenarios::Scenario& s, std::optional<Eigen::Vector3d> start_world_m)
      : scenario(s), problem(scenarios::planner_problem(s)) {
    detail::check_steps_divide_slot(s);
    if (s.mission.takeoff_landing) {
      throw scenarios::ScenarioError(
          "mission.takeoff_landing: expected false for a flight flown slot by slot, got true");
    }
    if (s.planner.replan_every_slots != 0) {
      // The caller picks every slot: there is no plan to re-solve.
      std::string msg =
          "planner.replan_every_slots: expected 0 for a flight flown slot by slot, got ";
      msg += std::to_string(s.planner.replan_every_slots);
      throw scenarios::ScenarioError(msg);
    }
    start = start_world_m.value_or(
        Eigen::Vector3d(problem.bs_world_m.x(), problem.bs_world_m.y(), problem.altitude_m));
    planner::Plan plan;
    plan.slot_s = problem.power.slot_s;
    plan.gn_bits = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(problem.gn_world_m.size()));
    planner::PlanSummary& sum = plan.summary;
    sum.algorithm = "session";
    sum.schedule = "given";
    sum.schedule_status = "given";
    sum.termination = "flown slot by slot";
    sum.init = "given";
    sum.min_slots = planner::min_slots(problem.power, problem.link.payload == radio::Payload::fdr
                                                          ? problem.link.fdr.relay_max_power_w
                                                          : 0.0);
    sum.max_slots = planner::max_slots(problem.power, 0.0);
    record = detail::begin_record(s, problem, std::move(plan));
    engine = detail::make_session_engine(s, record.plan, start);
    loop = std::make_unique<detail::RunLoop>(s, problem, record, *engine);
  }

  bool ended() const {
    return finished || depleted || engine->state().outcome != physics::FlightOutcome::flying;
  }

  // The plan's columns for the new slot n, as planner::evaluate_plan fills them (the slot's
  // speed from the previous waypoint, the start for n = 0).
  void append_slot(const Eigen::Vector3d& q, int k) {
    planner::Plan& p = record.plan;
    // A copy: the push_back below may move the waypoints.
    const Eigen::Vector3d from = p.position_m.empty() ? start : p.position_m.back();
    p.position_m.push_back(q);
    p.served_gn.push_back(k);
    const std::size_t n = p.position_m.size() - 1;
    const double speed_mps = (q - from).norm() / p.slot_s;
    radio::LinkSample link;
    if (k >= 0) link = planner::planned_link(problem, static_cast<std::size_t>(k), p.position_m, n);
    p.slot_speed_mps.push_back(speed_mps);
    p.slot_relay_power_w.push_back(k >= 0 ? link.relay_power_w : 0.0);
    p.slot_snr.push_back(k >= 0 ? link.snr : 0.0);
    p.slot_rate_bps.push_back(k >= 0 ? link.rate_bps : 0.0);
    p.slot_power_w.push_back(
        planner::slot_power_w(problem.power, speed_mps, p.slot_relay_power_w[n]));
    if (k >= 0) p.gn_bits[k] += p.slot_rate_bps[n] * p.slot_s;
    planner::PlanSummary& sum = p.summary;
    sum.slots = static_cast<int>(n + 1);
    sum.energy_j += p.slot_power_w[n] * p.slot_s;
    sum.r_min_bits = p.gn_bits.size() > 0 ? p.gn_bits.minCoeff() : 0.0;
  }
};

FlightSession::FlightSession(const scenarios::Scenario& scenario,
                             std::optional<Eigen::Vector3d> start_world_m)
    : impl_(std::make_unique<Impl>(scenario, std::move(start_world_m))) {}
FlightSession::~FlightSession() = default;
FlightSession::FlightSession(FlightSession&&) noexcept = default;
FlightSession& FlightSession::operator=(FlightSession&&) noexcept = default;

bool FlightSession::fly_slot(const Eigen::Vector3d& q_world_m, int served_gn,
                             const CancelCheck& cancel) {
  Impl& m = *impl_;
  const int k_count = static_cast<int>(m.problem.gn_world_m.size());
  if (served_gn < -1 || served_gn >= k_count) {
    // Appends, not "literal" + std::string: GCC 12 warns (-Wrestrict) on the latter.
    std::string msg = "served GN: expected -1 (idle) or 0..";
    msg += std::to_string(k_count - 1);
    msg += ", got ";
    msg += std::to_string(served_gn);
    throw std::invalid_argument(msg);
  }
  // As a given plan's waypoints (plan_from_arrays): a coordinate of 1e300 would price an
  // infinite power.
  if (!(q_world_m.array().abs() <= kMaxGivenWaypointAbsM).all()) {
    throw std::invalid_argument("waypoint: expected finite coordinates within +-1e6 m");
  }
  if (m.record.plan.position_m.size() >=
      static_cast<std::size_t>(scenarios::WorkLimits::kMaxSlots)) {
    throw std::invalid_argument("waypoint: a flight holds at most " +
                                std::to_string(scenarios::WorkLimits::kMaxSlots) + " slots");
  }
  throw_if_cancelled(cancel);
  if (m.ended()) return false;
  m.append_slot(q_world_m, served_gn);
  m.loop->slots_changed();
  m.engine->begin_slot();
  const double dt = m.scenario.physics.step_s;
  const auto end_step = static_cast<long>(std::llround(m.engine->duration_s() / dt));
  const long cancel_every = std::max(1L, std::lround(1.0 / dt));
  const bool playback = !m.engine->rigid_body();
  for (long i = m.loop->steps(); i < end_step; ++i) {
    if (i % cancel_every == 0) throw_if_cancelled(cancel);
    if (!m.loop->step()) break;
    // The steps' rectangle rule sums a plan's slot energies to rounding, so a plan priced
    // within the battery (C4) is not cut short by the last bit.
    if (playback && m.engine->state().energy_j > m.record.battery_j * (1.0 + 1e-12)) {
      m.depleted = true;
      m.record.battery_depleted_at_s = m.engine->state().t_s;
      break;
    }
  }
  return true;
}

int FlightSession::slots() const {
  return static_cast<int>(impl_->record.plan.position_m.size());
}
bool FlightSession::ended() const {
  return impl_->ended();
}
const FlightSample& FlightSession::state() const {
  return impl_->engine->state();
}
physics::FlightOutcome FlightSession::outcome() const {
  if (impl_->finished) return impl_->record.outcome;
  return impl_->depleted ? physics::FlightOutcome::battery_depleted
                         : impl_->engine->state().outcome;
}
const Eigen::VectorXd& FlightSession::gn_bits() const {
  return impl_->record.flown_gn_bits;
}
const Eigen::Vector3d& FlightSession::start_world_m() const {
  return impl_->start;
}
const planner::Problem& FlightSession::problem() const {
  return impl_->problem;
}
const RunRecord& FlightSession::record() const {
  return impl_->record;
}

RunRecord FlightSession::finish() {
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("FlightSession::finish: called twice");
  const bool flying = !m.ended();
  m.finished = true;
  m.loop->end(flying);
  RunRecord& r = m.record;
  if (m.depleted) {
    r.outcome = physics::FlightOutcome::battery_depleted;
    r.outcome_time_s = r.battery_depleted_at_s;
  }
  planner::PlanSummary& sum = r.plan.summary;
  sum.outage_gns.clear();
  for (Eigen::Index k = 0; k < r.plan.gn_bits.size(); ++k) {
    if (!(r.plan.gn_bits[k] > 0.0)) sum.outage_gns.push_back(static_cast<int>(k));
  }
  r.wall_time_fly_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - m.t0).count();
  if (!r.plan.position_m.empty()) price_by_every_model(m.scenario, m.problem, r);
  return std::move(r);
}

}  // namespace skyrelay::cosim
