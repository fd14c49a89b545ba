#include "skyrelay/cosim/run.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/flight.hpp"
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

// Steps per slot must be whole: the radio and the schedule switch at slot boundaries.
void check_steps_divide_slot(const scenarios::Scenario& s) {
  const double ratio = s.planner.slot_s / s.physics.step_s;
  const double whole = std::round(ratio);
  if (whole < 1.0 || std::abs(ratio - whole) > 1e-9 * ratio) {
    std::ostringstream msg;
    msg << "physics.step_s: expected a divisor of planner.slot_s = " << s.planner.slot_s
        << " s, got " << s.physics.step_s << " s";
    throw scenarios::ScenarioError(msg.str());
  }
  if (s.physics.engine == "bullet") {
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

}  // namespace

RunRecord run(const scenarios::Scenario& s) {
  check_steps_divide_slot(s);  // before planning: validate inputs before any work
  const planner::Problem problem = scenarios::planner_problem(s);
  const auto t_plan = Clock::now();
  planner::Plan plan = planner::make_plan(problem, scenarios::planner_options(s));
  const double wall_plan_s = seconds_since(t_plan);
  RunRecord r = fly_plan(s, std::move(plan));
  r.wall_time_plan_s = wall_plan_s;
  return r;
}

RunRecord fly_plan(const scenarios::Scenario& s, planner::Plan plan) {
  check_steps_divide_slot(s);
  const long decimation =
      std::max(1L, std::lround(1.0 / (s.physics.log_rate_hz * s.physics.step_s)));

  RunRecord r;
  r.scenario_yaml = scenarios::to_yaml(s);
  r.seed = s.seed;
  r.payload = s.payload.type == scenarios::PayloadType::ris ? "ris" : "fdr";
  const planner::Problem problem = scenarios::planner_problem(s);
  r.gn_world_m = problem.gn_world_m;
  r.bs_world_m = problem.bs_world_m;
  r.area_side_m = s.area.side_m;
  r.power_model = s.planner.power_model;
  r.altitude_m = s.uav.altitude_m;
  r.payload_size =
      s.payload.type == scenarios::PayloadType::ris ? s.payload.elements : s.payload.antennas;
  r.battery_j = problem.power.battery_j;
  r.plan = std::move(plan);

  // Fly: the radio is evaluated at every step for the GN of the slot being flown, from the
  // flown position; delivered bits are integrated with the rectangle rule.
  const auto t_fly = Clock::now();
  std::unique_ptr<FlightEngine> engine = make_flight_engine(s, r.plan);
  r.engine = engine->name();
  r.rigid_body = engine->rigid_body();
  const double dt = s.physics.step_s;
  // The rigid body owns all the power: the FDR's transmit power at the true distances is
  // passed to it step by step ((1 + alpha) P_u of eq. (16)); the kinematic playback draws the
  // plan's slot power, which includes it.
  const double relay_factor = r.rigid_body ? problem.power.relay_power_factor : 0.0;
  const auto total_steps = static_cast<long>(std::llround(engine->duration_s() / dt));
  const auto n_slots = r.plan.position_m.size();
  r.slot_energy_flown_j.assign(n_slots, 0.0);
  r.flown_gn_bits = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(problem.gn_world_m.size()));
  r.power_source = physics::to_string(s.physics.power);
  if (r.rigid_body && s.physics.power == scenarios::PowerSource::bemt) {
    r.vehicle = scenarios::vehicle_name(s);
  }
  // Radio v2: links from the flown pose (radio/oriented.hpp); off, the paper's link as before.
  const radio::OrientedModel oriented = scenarios::oriented_model(s);
  r.radio_v2 = oriented.attitude_aware || oriented.channel != radio::Channel::free_space;
  r.attitude_aware = oriented.attitude_aware;
  r.channel = std::string(radio::name_of(radio::kChannelNames, oriented.channel));
  r.phase_tracking =
      std::string(radio::name_of(radio::kPhaseTrackingNames, oriented.ris.phase_tracking));
  r.channel_seed = derive_seed(s.seed, 2);
  Rng channel_rng(r.channel_seed);
  radio::HopGains hops;
  int hops_slot = -1;
  std::vector<long> slot_steps;
  if (r.radio_v2) {
    r.slot_snr_flown.assign(n_slots, 0.0);
    r.slot_bits_flown.assign(n_slots, 0.0);
    slot_steps.assign(n_slots, 0);
  }
  long i = 0;
  for (; i < total_steps; ++i) {
    const FlightSample& f = engine->state();
    if (f.outcome != physics::FlightOutcome::flying) break;
    const int slot = engine->slot_at(f.t_s + 0.5 * dt);
    const int served = slot >= 0 ? r.plan.served_gn[static_cast<std::size_t>(slot)] : -1;
    radio::LinkSample link;
    radio::OrientedDetail detail;
    if (served >= 0 && !r.radio_v2) {
      link = radio::evaluate(problem.link, problem.gn_world_m[static_cast<std::size_t>(served)],
                             f.p_world_m, problem.bs_world_m);
      r.flown_gn_bits[served] += link.rate_bps * dt;
    } else if (served >= 0) {
      const auto n = static_cast<std::size_t>(slot);
      const Eigen::Vector3d& p_gn = problem.gn_world_m[static_cast<std::size_t>(served)];
      if (slot != hops_slot) {  // block fading: one draw per slot, at its first step
        hops = radio::draw_hop_gains(oriented, p_gn, f.p_world_m, problem.bs_world_m, channel_rng);
        hops_slot = slot;
      }
      const radio::Pose flown{f.p_world_m, f.q_world_body.toRotationMatrix()};
      // The phases of slot n were set for its GN and the BS at the plan's pose: q[n], level
      // (or at the steady tilt, planner.attitude_aware).
      const radio::Pose nominal = planner::nominal_pose(problem, r.plan.position_m, n);
      link = radio::evaluate_oriented(problem.link, oriented, p_gn, flown, problem.bs_world_m,
                                      nominal, hops, &detail);
      r.flown_gn_bits[served] += link.rate_bps * dt;
      r.slot_snr_flown[n] += link.snr;
      r.slot_bits_flown[n] += link.rate_bps * dt;
      ++slot_steps[n];
    }
    if (i % decimation == 0) {
      record(r.trace, f, served, served >= 0 ? &link : nullptr);
      if (r.radio_v2) record_v2(r.trace, served >= 0 ? &detail : nullptr);
    }
    const double energy_before_j = f.energy_j;
    engine->set_external_power_w(relay_factor * link.relay_power_w);
    engine->step();
    const double drawn_j = engine->state().energy_j - energy_before_j;
    if (slot >= 0) {
      r.slot_energy_flown_j[static_cast<std::size_t>(slot)] += drawn_j;
    } else {
      r.takeoff_landing_energy_j += drawn_j;
    }
  }
  if (i == total_steps) engine->finish();
  const FlightSample& end = engine->state();
  if (end.battery_depleted)
    r.battery_depleted_at_s = end.depleted_at_s >= 0 ? end.depleted_at_s : end.t_s;
  r.outcome = end.outcome;
  r.crash_cause = end.crash_cause;
  r.outcome_time_s = end.outcome_time_s;
  // Final state at touch-down (or where the flight ended), so the log ends there.
  record(r.trace, end, -1, nullptr);
  if (r.radio_v2) {
    record_v2(r.trace, nullptr);
    for (std::size_t n = 0; n < n_slots; ++n) {
      r.slot_snr_flown[n] = slot_steps[n] > 0 ? r.slot_snr_flown[n] / slot_steps[n] : 0.0;
    }
  }
  r.steps = i;
  r.flight_time_s = end.t_s;
  r.flown_energy_j = end.energy_j;
  r.flown_r_min_bits = r.flown_gn_bits.size() > 0 ? r.flown_gn_bits.minCoeff() : 0.0;
  r.wall_time_fly_s = seconds_since(t_fly);
  return r;
}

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
  if (!p.outage_gns.empty()) {
    o << "outage           GN";
    for (int k : p.outage_gns) o << " " << k;
    o << " receive no bits\n";
  }
  o << std::setprecision(1);
  o << "energy           planned " << p.energy_j / 1e3 << " kJ, flown " << r.flown_energy_j / 1e3
    << " kJ of " << r.battery_j / 1e3 << " kJ battery\n";
  o << "flight           " << r.flight_time_s << " s";
  if (r.battery_depleted_at_s >= 0)
    o << " (battery depleted at " << r.battery_depleted_at_s << " s)";
  o << "\n";
  o << "outcome          " << physics::to_string(r.outcome);
  if (r.outcome == physics::FlightOutcome::crashed) {
    o << " (" << physics::to_string(r.crash_cause) << " at " << r.outcome_time_s << " s)";
  }
  o << ", physics " << r.power_source;
  if (!r.vehicle.empty()) o << " (" << r.vehicle << ")";
  if (r.takeoff_landing_energy_j > 0.0) {
    o << ", take-off and landing " << r.takeoff_landing_energy_j / 1e3 << " kJ";
  }
  o << "\n" << std::setprecision(3);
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
  j["flight_time_s"] = num(r.flight_time_s);
  j["engine"] = r.engine;
  j["steps"] = r.steps;
  j["outcome"] = physics::to_string(r.outcome);
  j["crash_cause"] = physics::to_string(r.crash_cause);
  j["outcome_time_s"] = num(r.outcome_time_s);
  j["power_source"] = r.power_source;
  j["vehicle"] = r.vehicle;
  j["takeoff_landing_energy_j"] = num(r.takeoff_landing_energy_j);
  j["outage_gns"] = p.outage_gns;
  j["wall_time_plan_s"] = num(r.wall_time_plan_s);
  j["wall_time_fly_s"] = num(r.wall_time_fly_s);
  // Invalid UTF-8 in a name is replaced, never an exception out of a summary.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace skyrelay::cosim
