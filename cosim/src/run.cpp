#include "skyrelay/cosim/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "run_loop.hpp"
#include "skyrelay/common/json_text.hpp"
#include "skyrelay/common/rng.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/flight.hpp"
#include "skyrelay/planner/replan.hpp"
#include "skyrelay/radio/link.hpp"
#include "skyrelay/radio/oriented.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/physics_model.hpp"

namespace skyrelay::cosim {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void record(Trace& tr, const FlightSample& f, int served, const radio::LinkSample* link) {
  tr.time_s.push_back(f.t_s);
  tr.position_m.push_back(f.p_world_m);
  tr.velocity_mps.push_back(f.v_world_mps);
  tr.reference_position_m.push_back(f.reference_p_world_m);
  tr.power_w.push_back(f.power_w);
  tr.energy_j.push_back(f.energy_j);
  const Eigen::Quaterniond& q = f.q_world_body;
  tr.attitude_wxyz.emplace_back(q.w(), q.x(), q.y(), q.z());
  tr.body_rate_radps.push_back(f.omega_body_radps);
  tr.motor_thrust_n.push_back(f.motor_thrust_n);
  tr.motor_power_w.push_back(f.motor_power_w);
  tr.served_gn.push_back(served);
  tr.snr_db.push_back(link ? linear_to_db(link->snr) : std::numeric_limits<double>::quiet_NaN());
  tr.rate_bps.push_back(link ? link->rate_bps : 0.0);
  tr.relay_power_w.push_back(link ? link->relay_power_w : 0.0);
  tr.rotor_speed_radps.push_back(f.rotor_speed_radps);
  tr.shaft_power_w.push_back(f.shaft_power_w);
  tr.battery_voltage_v.push_back(f.battery_voltage_v);
  tr.battery_current_a.push_back(f.battery_current_a);
  tr.state_of_charge.push_back(f.state_of_charge);
}

void record_v2(Trace& tr, const radio::OrientedDetail* d) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  tr.theta_in_rad.push_back(d ? d->theta_in_rad : nan);
  tr.theta_out_rad.push_back(d ? d->theta_out_rad : nan);
  tr.gain_in.push_back(d ? d->gain_in : nan);
  tr.gain_out.push_back(d ? d->gain_out : nan);
  tr.array_factor.push_back(d ? d->array_factor : nan);
  tr.hop1_gain.push_back(d ? d->hops.hop1 : nan);
  tr.hop2_gain.push_back(d ? d->hops.hop2 : nan);
}

// Re-solves the rest of r.plan as slot n0 begins (planner.replan_every_slots) from the bits
// delivered and the energy left, and has the engine fly the new waypoints if they moved.
void replan_in_flight(const planner::Problem& problem, RunRecord& r, FlightEngine& engine, int n0,
                      const planner::ReplanOptions& options) {
  const FlightSample& f = engine.state();
  // What the plan may still use: its budget (B_c less the reserve, and for the physics model
  // less what the pack cannot deliver) less the energy drawn. The rigid body's battery: what its
  // charge still holds (BEMT: internal losses included), less the same unplanned share.
  const double unplanned_j = r.battery_j - problem.power.battery_j;
  double left_j = problem.power.battery_j - f.energy_j;
  if (engine.rigid_body()) {
    left_j = std::min(left_j, f.state_of_charge * r.battery_j - unplanned_j);
  }
  planner::FlightProgress progress;
  progress.first_slot = n0;
  progress.delivered_bits = r.flown_gn_bits;
  progress.energy_left_j = left_j;
  if (!progress.delivered_bits.allFinite() || !std::isfinite(left_j)) {
    throw std::runtime_error("in-flight re-planning: non-finite delivered bits or energy");
  }
  planner::ReplanResult res = planner::replan(problem, r.plan, progress, options);
  bool finite = std::isfinite(res.scale) && std::isfinite(res.r_min_bits) &&
                std::isfinite(res.remaining_energy_j) && res.plan.gn_bits.allFinite();
  for (const Eigen::Vector3d& q : res.plan.position_m) finite = finite && q.allFinite();
  for (double p_w : res.plan.slot_power_w) finite = finite && std::isfinite(p_w);
  if (!finite) throw std::runtime_error("in-flight re-planning: non-finite plan");
  const bool moved = res.plan.position_m != r.plan.position_m;
  ReplanRecord rec;
  rec.first_slot = n0;
  rec.time_s = f.t_s;
  rec.delivered_bits = progress.delivered_bits;
  rec.energy_left_j = left_j;
  rec.scale = res.scale;
  rec.r_min_bits = res.r_min_bits;
  rec.stale_r_min_bits = res.stale_r_min_bits;
  rec.remaining_energy_j = res.remaining_energy_j;
  rec.served_gn = res.plan.served_gn;
  // The engine flies r.plan by reference: the same object, new contents.
  r.plan = std::move(res.plan);
  r.replans.push_back(std::move(rec));
  if (moved) engine.replan_from(n0);
}

}  // namespace

namespace detail {

void check_steps_divide_slot(const scenarios::Scenario& s) {
  const double ratio = s.planner.slot_s / s.physics.step_s;
  const double whole = std::round(ratio);
  if (whole < 1.0 || std::abs(ratio - whole) > 1e-9 * ratio) {
    std::ostringstream msg;
    msg << "physics.step_s: expected a divisor of planner.slot_s = " << s.planner.slot_s
        << " s, got " << s.physics.step_s << " s";
    throw scenarios::ScenarioError(msg.str());
  }
  if (s.physics.engine == scenarios::Engine::bullet) {
    const double per_update = 1.0 / (s.physics.controller_rate_hz * s.physics.step_s);
    if (per_update < 1.0 - 1e-9 ||
        std::abs(per_update - std::round(per_update)) > 1e-9 * per_update) {
      std::ostringstream msg;
      msg << "physics.controller_rate_hz: expected a rate whose period is a whole number of "
             "physics.step_s = "
          << s.physics.step_s << " s, got " << s.physics.controller_rate_hz << " Hz";
      throw scenarios::ScenarioError(msg.str());
    }
  }
}

RunRecord begin_record(const scenarios::Scenario& s, const planner::Problem& problem,
                       planner::Plan plan) {
  RunRecord r;
  r.scenario_yaml = scenarios::to_yaml(s);
  r.seed = s.seed;
  r.payload = name_of(scenarios::kPayloadTypeNames, s.payload.type);
  r.gn_world_m = problem.gn_world_m;
  r.bs_world_m = problem.bs_world_m;
  r.area_side_m = s.area.side_m;
  r.power_model = name_of(planner::kPowerModelNames, s.planner.power_model);
  r.altitude_m = s.uav.altitude_m;
  r.payload_size =
      s.payload.type == scenarios::PayloadType::ris ? s.payload.elements : s.payload.antennas;
  r.battery_j = problem.power.battery_nominal_j;
  r.budget_j = problem.power.battery_j;
  r.takeoff_landing_budget_j = scenarios::takeoff_landing_energy_j(s, problem.power);
  r.usable_j = (r.budget_j + r.takeoff_landing_budget_j) / (1.0 - s.planner.energy_reserve_fraction);
  r.plan = std::move(plan);
  return r;
}

RunLoop::RunLoop(const scenarios::Scenario& s, const planner::Problem& problem, RunRecord& r,
                 FlightEngine& engine)
    : problem_(problem),
      r_(r),
      engine_(engine),
      oriented_(scenarios::oriented_model(s)),
      dt_(s.physics.step_s),
      decimation_(std::max(1L, std::lround(1.0 / (s.physics.log_rate_hz * s.physics.step_s)))),
      // The rigid body owns all the power: the FDR's transmit power at the true distances is
      // passed to it step by step ((1 + alpha) P_u of eq. (16)); the kinematic playback draws
      // the plan's slot power, which includes it.
      relay_factor_(engine.rigid_body() ? problem.power.relay_power_factor : 0.0),
      channel_rng_(derive_seed(s.seed, 2)) {
  r.engine = engine.name();
  r.rigid_body = engine.rigid_body();
  r.flown_gn_bits = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(problem.gn_world_m.size()));
  r.power_source = physics::to_string(s.physics.power);
  // The kinematic playback has no failsafe: it flies the plan exactly.
  r.failsafe_action = r.rigid_body ? physics::to_string(s.physics.battery_failsafe) : "none";
  if (r.rigid_body && s.physics.power == scenarios::PowerSource::bemt) {
    r.vehicle = scenarios::vehicle_name(s);
  }
  // Radio v2: links from the flown pose (radio/oriented.hpp); off, the paper's link as before.
  r.radio_v2 = oriented_.attitude_aware || oriented_.channel != radio::Channel::free_space;
  r.attitude_aware = oriented_.attitude_aware;
  r.channel = std::string(radio::name_of(radio::kChannelNames, oriented_.channel));
  r.phase_tracking =
      std::string(radio::name_of(radio::kPhaseTrackingNames, oriented_.ris.phase_tracking));
  r.channel_seed = derive_seed(s.seed, 2);
  slots_changed();
}

void RunLoop::slots_changed() {
  const std::size_t n_slots = r_.plan.position_m.size();
  r_.slot_energy_flown_j.resize(n_slots, 0.0);
  if (r_.radio_v2) {
    r_.slot_snr_flown.resize(n_slots, 0.0);
    r_.slot_bits_flown.resize(n_slots, 0.0);
    slot_steps_.resize(n_slots, 0);
  }
}

bool RunLoop::step() {
  const FlightSample& f = engine_.state();
  if (f.outcome != physics::FlightOutcome::flying) return false;
  const int slot = engine_.slot_at(f.t_s + 0.5 * dt_);
  const int served = slot >= 0 ? r_.plan.served_gn[static_cast<std::size_t>(slot)] : -1;
  radio::LinkSample link;
  radio::OrientedDetail detail;
  if (served >= 0 && !r_.radio_v2) {
    link = radio::evaluate(problem_.link, problem_.gn_world_m[static_cast<std::size_t>(served)],
                           f.p_world_m, problem_.bs_world_m);
    r_.flown_gn_bits[served] += link.rate_bps * dt_;
  } else if (served >= 0) {
    const auto n = static_cast<std::size_t>(slot);
    const Eigen::Vector3d& p_gn = problem_.gn_world_m[static_cast<std::size_t>(served)];
    if (slot != hops_slot_) {  // block fading: one draw per slot, at its first step
      hops_ =
          radio::draw_hop_gains(oriented_, p_gn, f.p_world_m, problem_.bs_world_m, channel_rng_);
      hops_slot_ = slot;
    }
    const radio::Pose flown{f.p_world_m, f.q_world_body.toRotationMatrix()};
    // The phases of slot n were set for its GN and the BS at the plan's pose: q[n], level
    // (or at the steady tilt, planner.attitude_aware).
    const radio::Pose nominal = planner::nominal_pose(problem_, r_.plan.position_m, n);
    link = radio::evaluate_oriented(problem_.link, oriented_, p_gn, flown, problem_.bs_world_m,
                                    nominal, hops_, &detail);
    r_.flown_gn_bits[served] += link.rate_bps * dt_;
    r_.slot_snr_flown[n] += link.snr;
    r_.slot_bits_flown[n] += link.rate_bps * dt_;
    ++slot_steps_[n];
  }
  if (steps_ % decimation_ == 0) {
    record(r_.trace, f, served, served >= 0 ? &link : nullptr);
    if (r_.radio_v2) record_v2(r_.trace, served >= 0 ? &detail : nullptr);
  }
  const double energy_before_j = f.energy_j;
  engine_.set_external_power_w(relay_factor_ * link.relay_power_w);
  engine_.step();
  const double drawn_j = engine_.state().energy_j - energy_before_j;
  if (slot >= 0) {
    r_.slot_energy_flown_j[static_cast<std::size_t>(slot)] += drawn_j;
  } else {
    r_.takeoff_landing_energy_j += drawn_j;
  }
  ++steps_;
  return true;
}

void RunLoop::end(bool reached_end) {
  if (reached_end) engine_.finish();
  const FlightSample& end = engine_.state();
  if (end.battery_depleted)
    r_.battery_depleted_at_s = end.depleted_at_s >= 0 ? end.depleted_at_s : end.t_s;
  r_.outcome = end.outcome;
  r_.crash_cause = end.crash_cause;
  r_.outcome_time_s = end.outcome_time_s;
  r_.failsafe_low_s = end.failsafe_low_s;
  r_.failsafe_critical_s = end.failsafe_critical_s;
  r_.failsafe_emergency_s = end.failsafe_emergency_s;
  // Final state at touch-down (or where the flight ended), so the log ends there.
  record(r_.trace, end, -1, nullptr);
  if (r_.radio_v2) {
    record_v2(r_.trace, nullptr);
    for (std::size_t n = 0; n < slot_steps_.size(); ++n) {
      r_.slot_snr_flown[n] = slot_steps_[n] > 0 ? r_.slot_snr_flown[n] / slot_steps_[n] : 0.0;
    }
  }
  r_.steps = steps_;
  r_.flight_time_s = end.t_s;
  r_.flown_energy_j = end.energy_j;
  r_.flown_r_min_bits = r_.flown_gn_bits.size() > 0 ? r_.flown_gn_bits.minCoeff() : 0.0;
}

}  // namespace detail

namespace {
RunRecord fly_problem_plan(const scenarios::Scenario& s, const planner::Problem& problem,
                           planner::Plan plan, const CancelCheck& cancel,
                           const ProgressReport& progress, PlanCheck check);
}  // namespace

void price_by_every_model(const scenarios::Scenario& s, const planner::Problem& problem,
                          RunRecord& r) {
  r.slot_energy_drawn_j = 0.0;
  for (double e : r.slot_energy_flown_j) r.slot_energy_drawn_j += e;
  planner::Problem priced = problem;
  if (priced.power.steady.empty()) priced.power.steady = scenarios::steady_power_table(s);
  r.model_energies.clear();
  for (const auto& [name, kind] : planner::kPowerModelNames) {
    priced.power.model = kind;
    planner::Plan p = r.plan;
    planner::evaluate_plan(priced, p);
    const double e = p.summary.energy_j;
    r.model_energies.push_back({kind, e, e > 0.0 ? (r.slot_energy_drawn_j - e) / e : 0.0});
  }
}

RunRecord run(const scenarios::Scenario& s, const CancelCheck& cancel,
              const ProgressReport& progress, int planner_threads) {
  detail::check_steps_divide_slot(s);  // before planning: validate inputs before any work
  scenarios::check_power_model_covers_flight(s);
  const planner::Problem problem = scenarios::planner_problem(s);
  const auto t_plan = Clock::now();
  planner::PlannerOptions options = scenarios::planner_options(s);
  options.cancel = cancel;
  options.progress = progress;
  options.threads = planner_threads;
  planner::Plan plan = planner::make_plan(problem, options);
  const double wall_plan_s = seconds_since(t_plan);
  RunRecord r = fly_problem_plan(s, problem, std::move(plan), cancel, progress, PlanCheck::enforce);
  r.wall_time_plan_s = wall_plan_s;
  return r;
}

planner::Plan plan_from_arrays(const scenarios::Scenario& s, std::span<const double> position_m,
                               std::span<const std::int32_t> served_gn) {
  using Limits = scenarios::WorkLimits;
  const std::size_t n = served_gn.size();
  const auto fail = [](std::string msg) { throw std::invalid_argument("plan: " + msg); };
  if (position_m.size() != 3 * n) {
    fail("expected position_m of shape (N, 3) and served_gn of (N,), got " +
         std::to_string(position_m.size()) + " coordinates for " + std::to_string(n) + " slots");
  }
  if (n < 1 || n > static_cast<std::size_t>(Limits::kMaxSlots)) {
    fail("expected 1 to " + std::to_string(Limits::kMaxSlots) + " slots (N_max), got " +
         std::to_string(n));
  }
  const planner::Problem problem = scenarios::planner_problem(s);
  const auto k_count = static_cast<std::int32_t>(problem.gn_world_m.size());
  const double slots = static_cast<double>(n);
  if (slots * static_cast<double>(k_count) > Limits::kMaxLinkEvaluations) {
    fail(std::to_string(n) + " slots x " + std::to_string(k_count) + " GNs exceed " +
         std::to_string(static_cast<long>(Limits::kMaxLinkEvaluations)) + " links");
  }
  if (slots * problem.power.slot_s / s.physics.step_s > Limits::kMaxPhysicsSteps) {
    fail(std::to_string(n) + " slots of " + std::to_string(problem.power.slot_s) + " s exceed " +
         std::to_string(static_cast<long>(Limits::kMaxPhysicsSteps)) + " physics steps of " +
         std::to_string(s.physics.step_s) + " s");
  }
  for (std::size_t i = 0; i < position_m.size(); ++i) {
    if (!(std::abs(position_m[i]) <= kMaxGivenWaypointAbsM)) {
      fail("position_m[" + std::to_string(i / 3) + ", " + std::to_string(i % 3) + "] = " +
           std::to_string(position_m[i]) + ": expected a finite coordinate within +-1e6 m");
    }
  }
  planner::Plan p;
  p.slot_s = problem.power.slot_s;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t k = served_gn[i];
    if (k < -1 || k >= k_count) {
      fail("served_gn[" + std::to_string(i) + "] = " + std::to_string(k) +
           " is not -1 (idle) or a GN index (0 to " + std::to_string(k_count - 1) + ")");
    }
    p.position_m.emplace_back(position_m[3 * i], position_m[3 * i + 1], position_m[3 * i + 2]);
    p.served_gn.push_back(k);
  }
  planner::evaluate_plan(problem, p);
  p.summary.algorithm = "given";
  p.summary.schedule = "given";
  p.summary.schedule_status = "given";
  p.summary.termination = "plan given to fly()";
  return p;
}

RunRecord fly_plan(const scenarios::Scenario& s, planner::Plan plan, const CancelCheck& cancel,
                   const ProgressReport& progress, PlanCheck check) {
  detail::check_steps_divide_slot(s);
  return fly_problem_plan(s, scenarios::planner_problem(s), std::move(plan), cancel, progress,
                          check);
}

namespace {

// fly_plan with the scenario's planner problem already built (run() has it: building it again
// would tabulate the physics power model twice).
RunRecord fly_problem_plan(const scenarios::Scenario& s, const planner::Problem& problem,
                           planner::Plan plan, const CancelCheck& cancel,
                           const ProgressReport& progress, PlanCheck check) {
  // Every plan, the planner's or a given one, is checked before it flies: a plan the vehicle
  // cannot keep to is bad input, named by its slot and margin, not a flight that ends early.
  if (const auto bad = check == PlanCheck::enforce ? planner::check_plan(problem, plan)
                                                    : std::vector<planner::PlanViolation>{};
      !bad.empty()) {
    std::string msg = "plan outside the vehicle's limits:";
    for (const planner::PlanViolation& v : bad) msg += "\n  " + v.message;
    throw scenarios::ScenarioError(msg);
  }
  RunRecord r = detail::begin_record(s, problem, std::move(plan));

  // Fly: the radio is evaluated at every step for the GN of the slot being flown, from the
  // flown position; delivered bits are integrated with the rectangle rule.
  const auto t_fly = Clock::now();
  std::unique_ptr<FlightEngine> engine = make_flight_engine(s, r.plan);
  auto total_steps = static_cast<long>(std::llround(engine->duration_s() / s.physics.step_s));
  // A second of simulated flight between polls: milliseconds of wall time.
  const long cancel_every = std::max(1L, std::lround(1.0 / s.physics.step_s));
  detail::RunLoop loop(s, problem, r, *engine);
  const int replan_every = s.planner.replan_every_slots;
  r.replan_every_slots = replan_every;
  r.initial_r_min_bits = r.plan.summary.r_min_bits;
  r.initial_energy_j = r.plan.summary.energy_j;
  planner::ReplanOptions replan_options;
  replan_options.milp = scenarios::planner_options(s).milp;
  int next_replan = replan_every;
  const auto n_slots = static_cast<int>(r.plan.position_m.size());
  double depleted_at_s = -1.0;
  long i = 0;
  for (; i < total_steps; ++i) {
    if (i % cancel_every == 0) {
      throw_if_cancelled(cancel);
      report_progress(progress,
                      {"flying", double(i) * s.physics.step_s, engine->duration_s(), "s"});
    }
    if (replan_every > 0 && next_replan < n_slots) {
      // The slot this step flies, as the loop body sees it: replan as slot next_replan begins.
      const int slot = engine->slot_at(engine->state().t_s + 0.5 * s.physics.step_s);
      if (slot >= next_replan && engine->state().outcome == physics::FlightOutcome::flying) {
        replan_in_flight(problem, r, *engine, slot, replan_options);
        next_replan = slot + replan_every;
        total_steps =
            std::max(i, static_cast<long>(std::llround(engine->duration_s() / s.physics.step_s)));
      }
    }
    if (!loop.step()) break;
    // A battery failsafe or a fall flies on past the plan's end.
    if (i + 1 == total_steps) {
      total_steps = std::max(
          total_steps, static_cast<long>(std::llround(engine->duration_s() / s.physics.step_s)));
    }
    // The kinematic playback has no battery of its own: it ends where the plan's energy
    // passes the battery, as a FlightSession's does, so every engine accounts energy alike
    // (rounding aside: the steps sum a plan's slot energies to the last bits).
    if (!engine->rigid_body() && engine->state().energy_j > r.battery_j * (1.0 + 1e-12)) {
      depleted_at_s = engine->state().t_s;
      break;
    }
  }
  loop.end(i == total_steps && depleted_at_s < 0.0);
  if (depleted_at_s >= 0.0) {
    r.battery_depleted_at_s = depleted_at_s;
    r.outcome = physics::FlightOutcome::battery_depleted;
    r.outcome_time_s = depleted_at_s;
  }
  r.wall_time_fly_s = seconds_since(t_fly);
  price_by_every_model(s, problem, r);
  return r;
}

}  // namespace

int exit_code(const RunRecord& r) {
  return r.outcome == physics::FlightOutcome::crashed ? 3 : 0;
}

std::string summary_text(const RunRecord& r) {
  const planner::PlanSummary& p = r.plan.summary;
  std::ostringstream o;
  o << std::fixed;
  o << "payload          " << r.payload << ", " << r.gn_world_m.size() << " ground nodes, seed "
    << r.seed << "\n";
  o << "planner          " << p.algorithm << " / " << p.schedule << " schedule ("
    << p.schedule_status << "), " << p.termination << "\n";
  o << "slots            N = " << p.slots << " of " << std::setprecision(2) << r.plan.slot_s
    << " s (N_min " << p.min_slots << ", N_max " << p.max_slots << ")\n";
  o << std::setprecision(3);
  o << "r_min planned    " << p.r_min_bits / 1e6 << " Mbit (schedule bound "
    << p.schedule_bound_bits / 1e6 << " Mbit, gap " << std::setprecision(2)
    << 100.0 * p.schedule_gap << " %)\n";
  o << std::setprecision(3);
  o << "r_min flown      " << r.flown_r_min_bits / 1e6 << " Mbit (" << r.engine << " flight, "
    << r.steps << " steps)\n";
  if (r.radio_v2) {
    o << "radio            "
      << (r.attitude_aware ? "links from the flown pose" : "ideal orientation") << ", "
      << r.channel;
    if (r.attitude_aware && r.payload == "ris") o << ", RIS phases per " << r.phase_tracking;
    o << "\n";
  }
  if (!r.replans.empty()) {
    o << "replans          " << r.replans.size() << ", every " << r.replan_every_slots
      << " slots (r_min planned first " << r.initial_r_min_bits / 1e6 << " Mbit, lowest pull "
      << std::setprecision(2);
    double lowest = 1.0;
    for (const ReplanRecord& rp : r.replans) lowest = std::min(lowest, rp.scale);
    o << lowest << ")\n" << std::setprecision(3);
  }
  if (!p.outage_gns.empty()) {
    o << "outage           GN";
    for (int k : p.outage_gns) o << " " << k;
    o << " receive no bits\n";
  }
  o << std::setprecision(1);
  o << "energy           planned " << p.energy_j / 1e3 << " kJ of a " << r.budget_j / 1e3
    << " kJ budget, flown " << r.flown_energy_j / 1e3 << " kJ of " << r.battery_j / 1e3
    << " kJ battery (" << r.usable_j / 1e3 << " kJ usable";
  if (r.takeoff_landing_budget_j > 0.0) {
    o << ", " << r.takeoff_landing_budget_j / 1e3 << " kJ budgeted for take-off and landing";
  }
  o << ")\n";
  o << "flight           " << r.flight_time_s << " s";
  if (r.battery_depleted_at_s >= 0)
    o << " (battery depleted at " << r.battery_depleted_at_s << " s)";
  o << "\n";
  if (r.failsafe_low_s >= 0 || r.failsafe_critical_s >= 0 || r.failsafe_emergency_s >= 0) {
    o << "failsafe         " << r.failsafe_action << ":";
    const char* sep = " ";
    for (const auto& [name, t] :
         {std::pair{"low", r.failsafe_low_s}, std::pair{"critical", r.failsafe_critical_s},
          std::pair{"emergency", r.failsafe_emergency_s}}) {
      if (t < 0) continue;
      o << sep << name << " at " << t << " s";
      sep = ", ";
    }
    o << "\n";
  }
  o << "outcome          " << physics::to_string(r.outcome);
  if (r.outcome == physics::FlightOutcome::crashed) {
    o << " (" << physics::to_string(r.crash_cause) << " at " << r.outcome_time_s << " s)";
  }
  o << ", physics " << r.power_source;
  if (!r.vehicle.empty()) o << " (" << r.vehicle << ")";
  if (r.takeoff_landing_energy_j > 0.0) {
    o << ", take-off and landing " << r.takeoff_landing_energy_j / 1e3 << " kJ";
  }
  o << "\n";
  if (!r.model_energies.empty()) {
    o << "energy check     flown slots " << r.slot_energy_drawn_j / 1e3 << " kJ; priced";
    for (const ModelEnergy& m : r.model_energies) {
      o << (&m == &r.model_energies.front() ? " " : ", ") << name_of(planner::kPowerModelNames, m.model)
        << " " << m.energy_j / 1e3 << " kJ (" << std::showpos << 100.0 * m.rel_error
        << std::noshowpos << " %)";
    }
    o << "\n";
  }
  o << std::setprecision(3);
  o << "wall time        plan " << r.wall_time_plan_s << " s, fly " << r.wall_time_fly_s << " s\n";
  return o.str();
}

std::string summary_json(const RunRecord& r, const std::filesystem::path& log_path) {
  const planner::PlanSummary& p = r.plan.summary;
  // A library, not hand-written text: any path or name is escaped, and a non-finite number
  // becomes null rather than invalid JSON.
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::ordered_json j;
  j["log"] = log_path.string();
  j["payload"] = r.payload;
  j["seed"] = r.seed;
  j["algorithm"] = p.algorithm;
  j["schedule"] = p.schedule;
  j["schedule_status"] = p.schedule_status;
  j["termination"] = p.termination;
  j["slots"] = p.slots;
  j["slot_s"] = num(r.plan.slot_s);
  j["min_slots"] = p.min_slots;
  j["max_slots"] = p.max_slots;
  j["r_min_mbit"] = num(p.r_min_bits / 1e6);
  j["r_min_bits"] = num(p.r_min_bits);
  j["schedule_bound_bits"] = num(p.schedule_bound_bits);
  j["schedule_gap"] = num(p.schedule_gap);
  j["flown_r_min_bits"] = num(r.flown_r_min_bits);
  j["planned_energy_j"] = num(p.energy_j);
  j["flown_energy_j"] = num(r.flown_energy_j);
  j["battery_j"] = num(r.battery_j);
  j["usable_battery_j"] = num(r.usable_j);
  j["budget_j"] = num(r.budget_j);
  j["takeoff_landing_budget_j"] = num(r.takeoff_landing_budget_j);
  j["flight_time_s"] = num(r.flight_time_s);
  j["engine"] = r.engine;
  j["steps"] = r.steps;
  j["outcome"] = physics::to_string(r.outcome);
  j["crash_cause"] = physics::to_string(r.crash_cause);
  j["outcome_time_s"] = num(r.outcome_time_s);
  j["failsafe_action"] = r.failsafe_action;
  j["failsafe_low_s"] = num(r.failsafe_low_s);
  j["failsafe_critical_s"] = num(r.failsafe_critical_s);
  j["failsafe_emergency_s"] = num(r.failsafe_emergency_s);
  j["power_source"] = r.power_source;
  j["vehicle"] = r.vehicle;
  j["takeoff_landing_energy_j"] = num(r.takeoff_landing_energy_j);
  j["outage_gns"] = p.outage_gns;
  j["replans"] = r.replans.size();
  j["initial_r_min_bits"] = num(r.replans.empty() ? p.r_min_bits : r.initial_r_min_bits);
  // The flown plan priced by every analytic model, against what the flight drew in its slots.
  nlohmann::ordered_json v;
  v["slot_energy_drawn_j"] = num(r.slot_energy_drawn_j);
  for (const ModelEnergy& m : r.model_energies) {
    v[std::string(name_of(planner::kPowerModelNames, m.model))] = {
        {"energy_j", num(m.energy_j)}, {"rel_error", num(m.rel_error)}};
  }
  j["validation"] = v;
  j["wall_time_plan_s"] = num(r.wall_time_plan_s);
  j["wall_time_fly_s"] = num(r.wall_time_fly_s);
  // Invalid UTF-8 in a name is replaced, never an exception out of a summary.
  return json_text(j);
}

}  // namespace skyrelay::cosim
