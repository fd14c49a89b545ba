// Scenarios, plans, flights, runs, flight sessions and the physics validation.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include "core.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/cosim/session.hpp"
#include "skyrelay/cosim/validation.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::python {
namespace {

using scenarios::Scenario;
using PlanPtr = std::shared_ptr<planner::Plan>;
using RecordPtr = std::shared_ptr<cosim::RunRecord>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// SNR columns in dB as the log writes them: NaN where the slot is idle.
std::vector<double> snr_db(const std::vector<double>& snr, const std::vector<int>& served) {
  std::vector<double> out(snr.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = served[i] >= 0 ? linear_to_db(snr[i]) : kNaN;
  return out;
}

// The datasets and attributes of /plan (cosim/include/skyrelay/cosim/log.hpp), plus a few
// fields of the summary that the log does not hold.
py::tuple plan_columns(const planner::Plan& p, py::handle owner) {
  py::dict a;
  a["position_m"] = view(p.position_m, owner);
  a["served_gn"] = view(p.served_gn, owner);
  a["slot_power_w"] = view(p.slot_power_w, owner);
  a["slot_rate_bps"] = view(p.slot_rate_bps, owner);
  a["slot_speed_mps"] = view(p.slot_speed_mps, owner);
  a["slot_relay_power_w"] = view(p.slot_relay_power_w, owner);
  a["slot_snr_db"] = owned(snr_db(p.slot_snr, p.served_gn));
  a["gn_bits"] = view(p.gn_bits, owner);
  if (!p.n_sweep_slots.empty()) {
    a["n_sweep_slots"] = view(p.n_sweep_slots, owner);
    a["n_sweep_r_min_bits"] = view(p.n_sweep_r_min_bits, owner);
  }
  if (!p.iterations_r_min_bits.empty())
    a["iterations_r_min_bits"] = view(p.iterations_r_min_bits, owner);
  const planner::PlanSummary& s = p.summary;
  py::dict m;
  m["slots"] = static_cast<std::int64_t>(p.position_m.size());
  m["slot_s"] = p.slot_s;
  m["r_min_bits"] = s.r_min_bits;
  m["energy_j"] = s.energy_j;
  m["algorithm"] = s.algorithm;
  m["schedule"] = s.schedule;
  m["schedule_status"] = s.schedule_status;
  m["schedule_bound_bits"] = s.schedule_bound_bits;
  m["schedule_gap"] = s.schedule_gap;
  m["termination"] = s.termination;
  m["iterations"] = s.iterations;
  m["min_slots"] = s.min_slots;
  m["max_slots"] = s.max_slots;
  m["wall_time_s"] = s.wall_time_s;
  // Not in the log:
  m["outage_gns"] = s.outage_gns;
  m["init"] = s.init;
  m["size_m"] = s.size_m;
  m["sca_steps"] = s.sca_steps;
  m["candidates"] = s.candidates;
  return py::make_tuple(a, m);
}

// /sim, /radio and /validation of the log: (sim arrays, radio arrays, validation arrays,
// sim attrs, radio attrs, validation attrs).
py::tuple flight_columns(const cosim::RunRecord& r, py::handle owner) {
  const cosim::Trace& tr = r.trace;
  const planner::Plan& plan = r.plan;
  py::dict sim;
  sim["time_s"] = view(tr.time_s, owner);
  sim["position_m"] = view(tr.position_m, owner);
  sim["velocity_mps"] = view(tr.velocity_mps, owner);
  sim["reference_position_m"] = view(tr.reference_position_m, owner);
  sim["power_w"] = view(tr.power_w, owner);
  sim["energy_j"] = view(tr.energy_j, owner);
  if (r.rigid_body) {
    sim["attitude_wxyz"] = view(tr.attitude_wxyz, owner);
    sim["body_rate_radps"] = view(tr.body_rate_radps, owner);
    sim["motor_thrust_n"] = view(tr.motor_thrust_n, owner);
    sim["motor_power_w"] = view(tr.motor_power_w, owner);
    if (r.power_source == "bemt") {
      sim["rotor_speed_radps"] = view(tr.rotor_speed_radps, owner);
      sim["shaft_power_w"] = view(tr.shaft_power_w, owner);
      sim["battery_voltage_v"] = view(tr.battery_voltage_v, owner);
      sim["battery_current_a"] = view(tr.battery_current_a, owner);
      sim["state_of_charge"] = view(tr.state_of_charge, owner);
    }
  }
  py::dict sim_attrs;
  sim_attrs["outcome"] = physics::to_string(r.outcome);
  sim_attrs["outcome_time_s"] = r.outcome_time_s;
  sim_attrs["crash_cause"] = physics::to_string(r.crash_cause);
  sim_attrs["power_source"] = r.power_source;
  sim_attrs["vehicle"] = r.vehicle;
  sim_attrs["takeoff_landing_energy_j"] = r.takeoff_landing_energy_j;
  sim_attrs["engine"] = r.engine;
  sim_attrs["steps"] = static_cast<std::int64_t>(r.steps);
  sim_attrs["flight_time_s"] = r.flight_time_s;
  sim_attrs["energy_j"] = r.flown_energy_j;
  sim_attrs["battery_j"] = r.battery_j;
  if (r.battery_depleted_at_s >= 0) sim_attrs["battery_depleted_at_s"] = r.battery_depleted_at_s;

  py::dict radio;
  radio["served_gn"] = view(tr.served_gn, owner);
  radio["snr_db"] = view(tr.snr_db, owner);
  radio["rate_bps"] = view(tr.rate_bps, owner);
  radio["relay_power_w"] = view(tr.relay_power_w, owner);
  radio["gn_bits"] = view(r.flown_gn_bits, owner);
  py::dict radio_attrs;
  radio_attrs["r_min_bits"] = r.flown_r_min_bits;
  if (r.radio_v2) {
    radio["theta_in_rad"] = view(tr.theta_in_rad, owner);
    radio["theta_out_rad"] = view(tr.theta_out_rad, owner);
    radio["gain_in"] = view(tr.gain_in, owner);
    radio["gain_out"] = view(tr.gain_out, owner);
    radio["array_factor"] = view(tr.array_factor, owner);
    radio["hop1_gain"] = view(tr.hop1_gain, owner);
    radio["hop2_gain"] = view(tr.hop2_gain, owner);
    radio["slot_snr_planned_db"] = owned(snr_db(plan.slot_snr, plan.served_gn));
    radio["slot_snr_flown_db"] = owned(snr_db(r.slot_snr_flown, plan.served_gn));
    std::vector<double> bits(plan.slot_rate_bps.size());
    for (std::size_t i = 0; i < bits.size(); ++i) bits[i] = plan.slot_rate_bps[i] * plan.slot_s;
    radio["slot_bits_planned"] = owned(std::move(bits));
    radio["slot_bits_flown"] = view(r.slot_bits_flown, owner);
    radio_attrs["attitude_aware"] = static_cast<std::int64_t>(r.attitude_aware ? 1 : 0);
    radio_attrs["channel"] = r.channel;
    radio_attrs["phase_tracking"] = r.phase_tracking;
    radio_attrs["channel_seed"] = static_cast<std::int64_t>(r.channel_seed);  // as the log
  }

  py::dict validation;
  validation["slot_energy_sim_j"] = view(r.slot_energy_flown_j, owner);
  std::vector<double> model_j(plan.slot_power_w.size());
  for (std::size_t i = 0; i < model_j.size(); ++i) model_j[i] = plan.slot_power_w[i] * plan.slot_s;
  validation["slot_energy_model_j"] = owned(std::move(model_j));
  py::dict validation_attrs;
  const double model_energy_j = plan.summary.energy_j;
  validation_attrs["energy_sim_j"] = r.flown_energy_j;
  validation_attrs["energy_model_j"] = model_energy_j;
  validation_attrs["rel_error"] =
      model_energy_j > 0 ? (r.flown_energy_j - model_energy_j) / model_energy_j : 0.0;
  validation_attrs["power_model"] = r.power_model;
  return py::make_tuple(sim, radio, validation, sim_attrs, radio_attrs, validation_attrs);
}

// The root attributes and /scenario of the log: (root attrs, scenario arrays, scenario attrs).
py::tuple layout_columns(const cosim::RunRecord& r) {
  py::dict root;
  root["skyrelay_version"] = std::string(cosim::version());
  root["scenario"] = r.scenario_yaml;
  root["seed"] = static_cast<std::int64_t>(r.seed);
  root["payload"] = r.payload;
  root["engine"] = r.engine;
  py::dict arrays;
  arrays["gn_position_m"] = owned(r.gn_world_m);
  arrays["bs_position_m"] =
      owned(std::vector<double>{r.bs_world_m.x(), r.bs_world_m.y(), r.bs_world_m.z()});
  py::dict attrs;
  attrs["area_side_m"] = r.area_side_m;
  attrs["altitude_m"] = r.altitude_m;
  attrs["payload"] = r.payload;
  attrs["payload_size"] = static_cast<std::int64_t>(r.payload_size);
  return py::make_tuple(root, arrays, attrs);
}

std::vector<std::string> override_list(const std::vector<std::string>& overrides) {
  return overrides;
}

planner::Plan plan_from_arrays(const Scenario& s, const Eigen::MatrixXd& position_m,
                               const std::vector<int>& served_gn) {
  if (position_m.cols() != 3 || position_m.rows() != static_cast<Eigen::Index>(served_gn.size())) {
    throw std::invalid_argument("plan: expected position_m of shape (N, 3) and served_gn of (N,)");
  }
  const planner::Problem problem = scenarios::planner_problem(s);
  const int k_count = static_cast<int>(problem.gn_world_m.size());
  planner::Plan p;
  p.slot_s = problem.power.slot_s;
  for (Eigen::Index i = 0; i < position_m.rows(); ++i) {
    p.position_m.emplace_back(position_m.row(i).transpose());
    const int k = served_gn[static_cast<std::size_t>(i)];
    if (k < -1 || k >= k_count) {
      std::string msg = "plan: served_gn[";  // appends: GCC 12's -Wrestrict on "x" + string
      msg += std::to_string(i);
      msg += "] = ";
      msg += std::to_string(k);
      msg += " is not -1 (idle) or a GN index";
      throw std::invalid_argument(msg);
    }
    p.served_gn.push_back(k);
  }
  planner::evaluate_plan(problem, p);
  p.summary.algorithm = "given";
  p.summary.schedule = "given";
  p.summary.schedule_status = "given";
  p.summary.termination = "plan given to fly()";
  return p;
}

py::dict manoeuvre_dict(const cosim::ManoeuvreResult& m) {
  py::dict d;
  d["name"] = m.name;
  d["description"] = m.description;
  d["power_source"] = m.power_source;
  d["vehicle"] = m.vehicle;
  d["mass_kg"] = m.mass_kg;
  d["wind_mps"] = m.wind_mps;
  d["turbulence"] = m.turbulence;
  d["slots"] = m.slots;
  d["planned_s"] = m.planned_s;
  d["flown_s"] = m.flown_s;
  d["energy_physics_j"] = m.energy_physics_j;
  d["energy_paper_j"] = m.energy_paper_j;
  d["energy_kinematic_j"] = m.energy_kinematic_j;
  d["energy_zeng_j"] = m.energy_zeng_j;
  d["zeng_applies"] = m.zeng_applies;
  d["rel_error_paper"] = m.rel_error_paper;
  d["rel_error_kinematic"] = m.rel_error_kinematic;
  d["rel_error_zeng"] = m.rel_error_zeng;
  d["tracking_rms_m"] = m.tracking_rms_m;
  d["mean_shaft_power_w"] = m.mean_shaft_power_w;
  d["battery_depleted"] = m.battery_depleted;
  d["outcome"] = physics::to_string(m.outcome);
  d["slot_energy_physics_j"] = owned(m.slot_energy_physics_j);
  d["slot_energy_paper_j"] = owned(m.slot_energy_paper_j);
  d["slot_energy_kinematic_j"] = owned(m.slot_energy_kinematic_j);
  d["slot_energy_zeng_j"] = owned(m.slot_energy_zeng_j);
  d["time_s"] = owned(m.time_s);
  d["position_m"] = owned(m.position_m);
  d["reference_position_m"] = owned(m.reference_position_m);
  return d;
}

py::dict speed_sweep_dict(const cosim::SpeedSweep& s) {
  py::dict d;
  d["vehicle"] = s.vehicle;
  d["power_source"] = s.power_source;
  d["payload"] = s.payload;
  d["mass_kg"] = s.mass_kg;
  d["speed_mps"] = owned(s.speed_mps);
  d["power_physics_w"] = owned(s.power_physics_w);
  d["shaft_power_physics_w"] = owned(s.shaft_power_physics_w);
  d["power_paper_w"] = owned(s.power_paper_w);
  d["power_paper_hover_wind_w"] = owned(s.power_paper_hover_wind_w);
  d["power_zeng_w"] = owned(s.power_zeng_w);
  d["power_kinematic_w"] = owned(s.power_kinematic_w);
  d["momentum_ideal_power_w"] = owned(s.momentum_ideal_power_w);
  d["pitch_deg"] = owned(s.pitch_deg);
  d["outcome"] = s.outcome;
  return d;
}

py::dict static_power_dict(const cosim::StaticPowerComparison& c) {
  py::dict d;
  d["vehicle"] = c.vehicle;
  d["motor_fit"] = c.motor_fit;
  d["weight_kg"] = owned(c.weight_kg);
  d["power_physics_w"] = owned(c.power_physics_w);
  d["power_fit_w"] = owned(c.power_fit_w);
  d["saturated"] = c.saturated;
  return d;
}

py::dict session_state(const cosim::FlightSession& s) {
  const cosim::FlightSample& f = s.state();
  py::dict d;
  d["t_s"] = f.t_s;
  d["position_m"] = owned(std::vector<double>{f.p_world_m.x(), f.p_world_m.y(), f.p_world_m.z()});
  d["velocity_mps"] =
      owned(std::vector<double>{f.v_world_mps.x(), f.v_world_mps.y(), f.v_world_mps.z()});
  d["power_w"] = f.power_w;
  d["energy_j"] = f.energy_j;
  d["battery_j"] = s.record().battery_j;
  d["gn_bits"] =
      owned(std::vector<double>(s.gn_bits().data(), s.gn_bits().data() + s.gn_bits().size()));
  d["slots"] = s.slots();
  d["ended"] = s.ended();
  d["outcome"] = physics::to_string(s.outcome());
  return d;
}

}  // namespace

void register_runs(py::module_& m) {
  // ---- Scenario
  py::class_<Scenario>(m, "Scenario",
                       "A resolved, validated scenario (C++ skyrelay::scenarios::Scenario). Use "
                       "skyrelay.Scenario, which wraps it.")
      .def_static(
          "load_text",
          [](const std::string& text, const std::string& source,
             const std::vector<std::string>& overrides) {
            return scenarios::load_scenario(text, source, override_list(overrides));
          },
          py::arg("text"), py::arg("source"), py::arg("overrides") = std::vector<std::string>{},
          "Scenario from YAML text over the defaults (the embedded default scenario, which every "
          "file inherits), then `overrides` ('key=value', value parsed as YAML). `source` names "
          "it in errors.")
      .def_static(
          "load_file",
          [](const std::string& path, const std::vector<std::string>& overrides) {
            return scenarios::load_scenario_file(path, overrides);
          },
          py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
          "Scenario from a YAML file (as `skyrelay run FILE --set ...`).")
      .def_static(
          "load_default",
          [](const std::vector<std::string>& overrides) {
            return scenarios::load_default_scenario(overrides);
          },
          py::arg("overrides") = std::vector<std::string>{},
          "The embedded default scenario (the paper's Fig. 5 setting) with overrides.")
      .def(
          "to_yaml", [](const Scenario& s) { return scenarios::to_yaml(s); },
          "Fully resolved YAML: every key, GN positions listed.")
      .def(
          "model",
          [](const Scenario& s) {
            const planner::Problem p = scenarios::planner_problem(s);
            py::dict d;
            d["gn_position_m"] = owned(p.gn_world_m);
            d["bs_position_m"] =
                owned(std::vector<double>{p.bs_world_m.x(), p.bs_world_m.y(), p.bs_world_m.z()});
            d["altitude_m"] = p.altitude_m;
            d["area_side_m"] = p.area_side_m;
            d["battery_j"] = p.power.battery_j;
            d["slot_s"] = p.power.slot_s;
            d["max_speed_mps"] = p.power.max_speed_mps;
            d["step_s"] = s.physics.step_s;
            d["engine"] = s.physics.engine;
            d["payload"] = s.payload.type == scenarios::PayloadType::ris ? "ris" : "fdr";
            d["max_slots"] = planner::max_slots(p.power, 0.0);
            d["min_slots"] = planner::min_slots(p.power, p.link.payload == radio::Payload::fdr
                                                             ? p.link.fdr.relay_max_power_w
                                                             : 0.0);
            d["hover_power_w"] = planner::slot_power_w(p.power, 0.0, 0.0);
            return d;
          },
          "SI quantities the planner derives from the scenario (GN and BS positions, battery, "
          "slot, speed limit, N_min and N_max).");
  m.def("default_scenario_yaml", &scenarios::default_scenario_yaml,
        "YAML text of the embedded default scenario file.");

  // ---- Plan
  py::class_<planner::Plan, PlanPtr>(m, "Plan", "A plan (C++ skyrelay::planner::Plan).")
      .def(
          "columns",
          [](py::object self) { return plan_columns(self.cast<const planner::Plan&>(), self); },
          "(arrays, summary): /plan of the log as numpy views owned by this plan.");
  m.def(
      "plan",
      [](const Scenario& s) {
        return without_gil([&s, cancel = python_cancel_check()] {
          planner::PlannerOptions options = scenarios::planner_options(s);
          options.cancel = cancel;
          return std::make_shared<planner::Plan>(
              planner::make_plan(scenarios::planner_problem(s), options));
        });
      },
      py::arg("scenario"),
      "Plans the scenario (planner::make_plan, as `skyrelay run` does) without the GIL.");
  m.def(
      "plan_from_arrays",
      [](const Scenario& s, const Eigen::MatrixXd& position_m, const std::vector<int>& served_gn) {
        return std::make_shared<planner::Plan>(plan_from_arrays(s, position_m, served_gn));
      },
      py::arg("scenario"), py::arg("position_m"), py::arg("served_gn"),
      "A plan of given waypoints (N, 3) and served GNs (N,), priced by planner::evaluate_plan.");

  // ---- Record (a run or a flight)
  py::class_<cosim::RunRecord, RecordPtr>(m, "Record", "What a run produced (cosim::RunRecord).")
      .def(
          "plan_columns",
          [](py::object self) {
            return plan_columns(self.cast<const cosim::RunRecord&>().plan, self);
          },
          "(arrays, summary) of /plan, views owned by this record.")
      .def(
          "flight_columns",
          [](py::object self) {
            return flight_columns(self.cast<const cosim::RunRecord&>(), self);
          },
          "(sim, radio, validation, sim attrs, radio attrs, validation attrs), views owned by "
          "this record.")
      .def("layout_columns", &layout_columns, "(root attrs, /scenario arrays, /scenario attrs).")
      .def("summary_text", &cosim::summary_text, "The summary `skyrelay run` prints.")
      .def(
          "summary_json",
          [](const cosim::RunRecord& r, const std::string& log) {
            return cosim::summary_json(r, log);
          },
          py::arg("log_path") = std::string(), "The summary `skyrelay run --json` prints.")
      .def_property_readonly("exit_code", &cosim::exit_code,
                             "The CLI's exit code for this outcome (3: crashed).")
      .def(
          "write_log",
          [](const cosim::RunRecord& r, const std::string& path) {
            without_gil([&] { cosim::write_run_log(path, r); });
          },
          py::arg("path"), "Writes the run log (cosim::write_run_log, as `skyrelay run`).");
  m.def(
      "fly",
      [](const Scenario& s, const planner::Plan& plan) {
        return without_gil([&s, &plan, cancel = python_cancel_check()] {
          return std::make_shared<cosim::RunRecord>(cosim::fly_plan(s, plan, cancel));
        });
      },
      py::arg("scenario"), py::arg("plan"),
      "Flies a plan (cosim::fly_plan: the scenario's engine, radio every step) without the GIL.");
  m.def(
      "run",
      [](const Scenario& s) {
        return without_gil([&s, cancel = python_cancel_check()] {
          return std::make_shared<cosim::RunRecord>(cosim::run(s, cancel));
        });
      },
      py::arg("scenario"), "Plans and flies (cosim::run, as `skyrelay run`) without the GIL.");

  // ---- FlightSession
  py::class_<cosim::FlightSession>(m, "Session",
                                   "A flight decided one slot at a time (cosim::FlightSession).")
      .def(py::init([](const Scenario& s, std::optional<Eigen::Vector3d> start) {
             return std::make_unique<cosim::FlightSession>(s, start);
           }),
           py::arg("scenario"), py::arg("start_m") = std::nullopt)
      .def(
          "fly_slot",
          [](cosim::FlightSession& s, const Eigen::Vector3d& q, int gn) {
            return without_gil(
                [&, cancel = python_cancel_check()] { return s.fly_slot(q, gn, cancel); });
          },
          py::arg("waypoint_m"), py::arg("served_gn"),
          "Flies the next slot to the waypoint serving GN served_gn (-1: idle); False if the "
          "flight had ended.")
      .def("state", &session_state, "The vehicle now, the bits delivered, slots flown.")
      .def_property_readonly("start_m",
                             [](const cosim::FlightSession& s) {
                               const Eigen::Vector3d& p = s.start_world_m();
                               return owned(std::vector<double>{p.x(), p.y(), p.z()});
                             })
      .def(
          "finish",
          [](cosim::FlightSession& s) { return std::make_shared<cosim::RunRecord>(s.finish()); },
          "Ends the flight and returns its record (like a run's).");

  // ---- Validation
  py::class_<cosim::ValidationReport, std::shared_ptr<cosim::ValidationReport>>(
      m, "ValidationReport", "What `skyrelay validate` computes (cosim::ValidationReport).")
      .def("text", &cosim::validation_report_text, "The tables `skyrelay validate` prints.")
      .def(
          "manoeuvres",
          [](const cosim::ValidationReport& r) {
            py::list l;
            for (const auto& x : r.manoeuvres) l.append(manoeuvre_dict(x));
            return l;
          },
          "One dict per canonical manoeuvre.")
      .def(
          "speed_sweeps",
          [](const cosim::ValidationReport& r) {
            py::list l;
            for (const auto& x : r.sweeps) l.append(speed_sweep_dict(x));
            return l;
          },
          "One dict per vehicle's level-flight speed sweep.")
      .def(
          "static_power",
          [](const cosim::ValidationReport& r) {
            py::list l;
            for (const auto& x : r.statics) l.append(static_power_dict(x));
            return l;
          },
          "One dict per static thrust-power comparison.")
      .def(
          "write_log",
          [](const cosim::ValidationReport& r, const std::string& path) {
            without_gil(
                [&] { cosim::write_validation_log(path, r.manoeuvres, r.sweeps, r.statics); });
          },
          py::arg("path"), "Writes validation.h5 (as `skyrelay validate`).");
  m.def(
      "validate",
      [](const std::vector<std::string>& overrides) {
        return without_gil([&] {
          return std::make_shared<cosim::ValidationReport>(cosim::run_validation(overrides));
        });
      },
      py::arg("overrides") = std::vector<std::string>{},
      "cosim::run_validation (as `skyrelay validate --set ...`) without the GIL.");
  m.def(
      "version", [] { return std::string(cosim::version()); }, "skyrelay's version.");
}

}  // namespace skyrelay::python
