// Scenarios, plans, flights, runs, flight sessions and the physics validation.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>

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

// The log's entries as dicts, by group: every value comes from cosim::visit_run_log, the
// one definition of what a run log holds, so these arrays and run.h5 cannot disagree.
class DictVisitor final : public cosim::RunLogVisitor {
 public:
  explicit DictVisitor(py::handle owner) : owner_(owner) {}

  struct Group {
    py::dict arrays, attrs;
  };
  Group& group(const std::string& name) { return groups_[name]; }

  void dataset(const cosim::run_log::Entry& e, std::span<const double> data,
               const std::vector<std::uint64_t>& dims, bool in_record) override {
    const auto [g, leaf] = split(e.object);
    group(g).arrays[py::str(leaf)] = log_array(data, dims, in_record, owner_);
  }
  void dataset(const cosim::run_log::Entry& e, std::span<const std::int32_t> data,
               const std::vector<std::uint64_t>& dims, bool in_record) override {
    const auto [g, leaf] = split(e.object);
    group(g).arrays[py::str(leaf)] = log_array(data, dims, in_record, owner_);
  }
  void attribute(const cosim::run_log::Entry& e, double v) override { put(e, py::float_(v)); }
  void attribute(const cosim::run_log::Entry& e, std::int64_t v) override { put(e, py::int_(v)); }
  void attribute(const cosim::run_log::Entry& e, const std::string& v) override {
    put(e, py::str(v));
  }

 private:
  // "/sim/time_s" -> ("sim", "time_s"); "/plan" -> ("plan", ""); "/" -> ("/", "").
  static std::pair<std::string, std::string> split(std::string_view object) {
    if (object == "/") return {"/", ""};
    const std::string_view rest = object.substr(1);
    const std::size_t slash = rest.find('/');
    if (slash == std::string_view::npos) return {std::string(rest), ""};
    return {std::string(rest.substr(0, slash)), std::string(rest.substr(slash + 1))};
  }
  void put(const cosim::run_log::Entry& e, py::object value) {
    const auto [g, leaf] = split(e.object);
    if (!leaf.empty()) return;  // an attribute of a dataset (GN id conventions): not a column
    group(g).attrs[py::str(std::string(e.name))] = std::move(value);
  }

  py::handle owner_;
  std::map<std::string, Group> groups_;
};

// /plan of the log (arrays, attributes), plus a few fields of the summary the log does not
// hold.
py::tuple plan_columns(const planner::Plan& p, py::handle owner,
                       const cosim::RunRecord* record = nullptr) {
  DictVisitor v(owner);
  // A run's /plan also holds its in-flight replans (/plan/replans/...), as in run.h5.
  if (record) {
    cosim::visit_run_log(*record, v);
  } else {
    cosim::visit_plan_log(p, v);
  }
  DictVisitor::Group& g = v.group("plan");
  const planner::PlanSummary& s = p.summary;
  g.attrs["outage_gns"] = s.outage_gns;
  g.attrs["init"] = s.init;
  g.attrs["size_m"] = s.size_m;
  g.attrs["sca_steps"] = s.sca_steps;
  g.attrs["candidates"] = s.candidates;
  return py::make_tuple(g.arrays, g.attrs);
}

// /sim, /radio and /validation of the log: (sim arrays, radio arrays, validation arrays,
// sim attrs, radio attrs, validation attrs).
py::tuple flight_columns(const cosim::RunRecord& r, py::handle owner) {
  DictVisitor v(owner);
  cosim::visit_run_log(r, v);
  return py::make_tuple(v.group("sim").arrays, v.group("radio").arrays,
                        v.group("validation").arrays, v.group("sim").attrs, v.group("radio").attrs,
                        v.group("validation").attrs);
}

// The root attributes and /scenario of the log: (root attrs, scenario arrays, scenario attrs).
py::tuple layout_columns(py::object self) {
  DictVisitor v(self);
  cosim::visit_run_log(self.cast<const cosim::RunRecord&>(), v);
  return py::make_tuple(v.group("/").attrs, v.group("scenario").arrays, v.group("scenario").attrs);
}

std::vector<std::string> override_list(const std::vector<std::string>& overrides) {
  return overrides;
}

// Row-major copies for cosim::plan_from_arrays, which checks them (the one definition of
// what a given plan may hold; fuzzed by fuzz/plan_arrays_fuzz.cpp).
planner::Plan plan_from_arrays(const Scenario& s, const Eigen::MatrixXd& position_m,
                               const std::vector<std::int32_t>& served_gn) {
  if (position_m.cols() != 3 || position_m.rows() != static_cast<Eigen::Index>(served_gn.size())) {
    throw std::invalid_argument("plan: expected position_m of shape (N, 3) and served_gn of (N,)");
  }
  std::vector<double> rows(static_cast<std::size_t>(position_m.size()));
  for (Eigen::Index i = 0; i < position_m.rows(); ++i) {
    for (Eigen::Index j = 0; j < 3; ++j)
      rows[static_cast<std::size_t>(3 * i + j)] = position_m(i, j);
  }
  return cosim::plan_from_arrays(s, rows, served_gn);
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

/// What Session.state() returns, copied under the session's lock (no Python object is made
/// there: the GIL is released while the lock is held).
struct SessionState {
  cosim::FlightSample sample;
  double battery_j = 0.0;
  std::vector<double> gn_bits;
  int slots = 0;
  bool ended = false;
  physics::FlightOutcome outcome = physics::FlightOutcome::flying;
};

SessionState copy_state(const cosim::FlightSession& s) {
  SessionState c;
  c.sample = s.state();
  c.battery_j = s.record().battery_j;
  c.gn_bits.assign(s.gn_bits().data(), s.gn_bits().data() + s.gn_bits().size());
  c.slots = s.slots();
  c.ended = s.ended();
  c.outcome = s.outcome();
  return c;
}

py::dict session_state(SessionState c) {
  const cosim::FlightSample& f = c.sample;
  py::dict d;
  d["t_s"] = f.t_s;
  d["position_m"] = owned(std::vector<double>{f.p_world_m.x(), f.p_world_m.y(), f.p_world_m.z()});
  d["velocity_mps"] =
      owned(std::vector<double>{f.v_world_mps.x(), f.v_world_mps.y(), f.v_world_mps.z()});
  d["power_w"] = f.power_w;
  d["energy_j"] = f.energy_j;
  d["battery_j"] = c.battery_j;
  d["gn_bits"] = owned(std::move(c.gn_bits));
  d["slots"] = c.slots;
  d["ended"] = c.ended;
  d["outcome"] = physics::to_string(c.outcome);
  return d;
}

/// A FlightSession that Python threads may share. Every call takes the session's own mutex
/// with the GIL released (while it waits and while it computes), so concurrent calls run one
/// after the other and a thread holding the GIL never waits for the mutex: the two locks
/// cannot deadlock, even when the work polls Ctrl-C under the GIL. After close() every call
/// raises RuntimeError.
class SharedSession {
 public:
  SharedSession(const Scenario& s, std::optional<Eigen::Vector3d> start)
      : session_(std::make_unique<cosim::FlightSession>(s, start)) {}

  /// f(session) under the lock, without the GIL.
  template <class F>
  auto with(const char* what, F&& f) {
    return without_gil([&] {
      std::lock_guard lock(mu_);
      if (!session_) {
        throw std::runtime_error(std::string("Session.") + what + ": the session is closed");
      }
      return f(*session_);
    });
  }
  void close() {
    without_gil([&] {
      std::lock_guard lock(mu_);
      session_.reset();
    });
  }
  bool closed() {
    return without_gil([&] {
      std::lock_guard lock(mu_);
      return !session_;
    });
  }

 private:
  std::mutex mu_;
  std::unique_ptr<cosim::FlightSession> session_;
};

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
            d["battery_j"] = p.power.battery_nominal_j;
            d["energy_budget_j"] = p.power.battery_j;  // what a plan may use (reserve off)
            d["slot_s"] = p.power.slot_s;
            d["max_speed_mps"] = p.power.max_speed_mps;
            d["step_s"] = s.physics.step_s;
            d["engine"] = std::string(name_of(scenarios::kEngineNames, s.physics.engine));
            d["payload"] = std::string(name_of(scenarios::kPayloadTypeNames, s.payload.type));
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
      [](const Scenario& s, int threads) {
        return without_gil([&s, threads, cancel = python_cancel_check()] {
          planner::PlannerOptions options = scenarios::planner_options(s);
          options.cancel = cancel;
          options.threads = threads;
          return std::make_shared<planner::Plan>(
              planner::make_plan(scenarios::planner_problem(s), options));
        });
      },
      py::arg("scenario"), py::arg("threads") = 0,
      "Plans the scenario (planner::make_plan, as `skyrelay run` does) without the GIL, the "
      "search over N on `threads` threads (0: all cores; the plan does not depend on it).");
  m.def(
      "plan_from_arrays",
      [](const Scenario& s, const Eigen::MatrixXd& position_m,
         const std::vector<std::int32_t>& served_gn) {
        return std::make_shared<planner::Plan>(plan_from_arrays(s, position_m, served_gn));
      },
      py::arg("scenario"), py::arg("position_m"), py::arg("served_gn"),
      "A plan of given waypoints (N, 3) and served GNs (N,), checked as cosim::plan_from_arrays "
      "checks it (finite, within the scenario's work limits) and priced by "
      "planner::evaluate_plan.");

  // ---- Record (a run or a flight)
  py::class_<cosim::RunRecord, RecordPtr>(m, "Record", "What a run produced (cosim::RunRecord).")
      .def(
          "plan_columns",
          [](py::object self) {
            const auto& r = self.cast<const cosim::RunRecord&>();
            return plan_columns(r.plan, self, &r);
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
      [](const Scenario& s, int threads) {
        return without_gil([&s, threads, cancel = python_cancel_check()] {
          return std::make_shared<cosim::RunRecord>(cosim::run(s, cancel, {}, threads));
        });
      },
      py::arg("scenario"), py::arg("threads") = 0,
      "Plans and flies (cosim::run, as `skyrelay run`) without the GIL; planner threads as "
      "plan().");

  // ---- FlightSession
  py::class_<SharedSession>(m, "Session",
                            "A flight decided one slot at a time (cosim::FlightSession). Safe to "
                            "share between threads: calls take the session's lock in turn, "
                            "without the GIL.")
      .def(py::init([](const Scenario& s, std::optional<Eigen::Vector3d> start) {
             return std::make_unique<SharedSession>(s, start);
           }),
           py::arg("scenario"), py::arg("start_m") = std::nullopt)
      .def(
          "fly_slot",
          [](SharedSession& s, const Eigen::Vector3d& q, int gn) {
            return s.with("fly_slot", [&, cancel = python_cancel_check()](cosim::FlightSession& f) {
              return f.fly_slot(q, gn, cancel);
            });
          },
          py::arg("waypoint_m"), py::arg("served_gn"),
          "Flies the next slot to the waypoint serving GN served_gn (-1: idle); False if the "
          "flight had ended.")
      .def(
          "state",
          [](SharedSession& s) {
            return session_state(
                s.with("state", [](cosim::FlightSession& f) { return copy_state(f); }));
          },
          "The vehicle now, the bits delivered, slots flown.")
      .def_property_readonly("start_m",
                             [](SharedSession& s) {
                               const Eigen::Vector3d p =
                                   s.with("start_m", [](cosim::FlightSession& f) {
                                     return Eigen::Vector3d(f.start_world_m());
                                   });
                               return owned(std::vector<double>{p.x(), p.y(), p.z()});
                             })
      .def(
          "finish",
          [](SharedSession& s) {
            return s.with("finish", [](cosim::FlightSession& f) {
              return std::make_shared<cosim::RunRecord>(f.finish());
            });
          },
          "Ends the flight and returns its record (like a run's).")
      .def("close", &SharedSession::close,
           "Releases the session; any later call raises RuntimeError. Idempotent.")
      .def_property_readonly("closed", &SharedSession::closed);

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
