#include "skyrelay/cosim/log.hpp"

#include <cmath>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <stdexcept>

#include "flatten.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log_layout.hpp"

namespace skyrelay::cosim {
using detail::flatten;

namespace L = run_log;

namespace {

using Dims = std::vector<std::uint64_t>;

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}

/// The log's sizes, by the symbols of the layout's shapes.
struct Sizes {
  std::uint64_t t = 0, n = 0, k = 0, c = 0, i = 0;

  std::uint64_t of(std::string_view symbol) const {
    if (symbol == "T") return t;
    if (symbol == "N") return n;
    if (symbol == "K") return k;
    if (symbol == "C") return c;
    if (symbol == "I") return i;
    return std::stoull(std::string(symbol));
  }
};

/// Writes entries of the layout: dims, units and description come from the table, so the
/// writer cannot disagree with it. Every series (shape "T,...") gets /sim/time_s as the
/// dimension scale of dim 0.
class LogWriter {
 public:
  LogWriter(H5Writer& w, const Sizes& sizes) : w_(w), sizes_(sizes) {}

  void put(const L::Entry& e, std::span<const double> data) {
    dataset(e, L::Type::f64, [&](const DatasetSpec& s) { w_.write(path(e), data, s); });
  }
  void put(const L::Entry& e, std::span<const std::int32_t> data) {
    dataset(e, L::Type::i32, [&](const DatasetSpec& s) { w_.write(path(e), data, s); });
  }
  void put(const L::Entry& e, double value) {
    check(e, L::Type::f64, true);
    w_.attr(std::string(e.object), std::string(e.name), value);
  }
  void put(const L::Entry& e, std::int64_t value) {
    check(e, L::Type::i64, true);
    w_.attr(std::string(e.object), std::string(e.name), value);
  }
  void put(const L::Entry& e, const std::string& value) {
    check(e, L::Type::str, true);
    w_.attr(std::string(e.object), std::string(e.name), value);
  }

 private:
  static std::string path(const L::Entry& e) { return std::string(e.object); }

  static void check(const L::Entry& e, L::Type type, bool attribute) {
    if (e.type != type || e.is_attribute() != attribute) {
      throw std::logic_error("run log: " + e.where() + " written with the wrong type or kind");
    }
  }

  template <class Write>
  void dataset(const L::Entry& e, L::Type type, Write&& write) {
    check(e, type, false);
    DatasetSpec spec;
    std::string_view s = e.shape;
    while (!s.empty()) {
      const std::size_t comma = s.find(',');
      spec.dims.push_back(sizes_.of(s.substr(0, comma)));
      s = comma == std::string_view::npos ? std::string_view{} : s.substr(comma + 1);
    }
    spec.units = e.units;
    spec.description = e.description;
    spec.time_series = e.shape.front() == 'T';
    write(spec);
    if (spec.time_series && &e != &L::sim::time_s) {
      w_.attach_scale(path(e), 0, std::string(L::sim::time_s.object));
    }
  }

  H5Writer& w_;
  Sizes sizes_;
};

}  // namespace

const char* version() {
  return SKYRELAY_VERSION;
}

void write_run_log(const std::filesystem::path& file, const RunRecord& r) {
  H5Writer h5(file);
  const planner::Plan& plan = r.plan;
  const planner::PlanSummary& ps = plan.summary;
  Sizes sizes;
  sizes.k = r.gn_world_m.size();
  sizes.n = plan.position_m.size();
  sizes.t = r.trace.time_s.size();
  sizes.c = plan.n_sweep_slots.size();
  sizes.i = plan.iterations_r_min_bits.size();
  const std::size_t n = sizes.n;
  LogWriter w(h5, sizes);
  const auto i64 = [](auto v) { return static_cast<std::int64_t>(v); };

  w.put(L::root_attr::skyrelay_version, std::string(version()));
  w.put(L::root_attr::layout_version, i64(L::kLayoutVersion));
  w.put(L::root_attr::conventions, std::string(L::conventions_text()));
  w.put(L::root_attr::scenario, r.scenario_yaml);
  w.put(L::root_attr::seed, i64(r.seed));
  w.put(L::root_attr::payload, r.payload);
  w.put(L::root_attr::engine, r.engine);

  w.put(L::scenario::gn_position_m, flatten(r.gn_world_m));
  w.put(L::scenario::bs_position_m,
        std::vector<double>{r.bs_world_m.x(), r.bs_world_m.y(), r.bs_world_m.z()});
  w.put(L::scenario_attr::area_side_m, r.area_side_m);
  w.put(L::scenario_attr::altitude_m, r.altitude_m);
  w.put(L::scenario_attr::payload, r.payload);
  w.put(L::scenario_attr::payload_size, i64(r.payload_size));

  w.put(L::plan::position_m, flatten(plan.position_m));
  w.put(L::plan::served_gn, plan.served_gn);
  w.put(L::gn_id_attr::plan_index_base, i64(0));
  w.put(L::gn_id_attr::plan_idle, i64(-1));
  w.put(L::plan::slot_power_w, plan.slot_power_w);
  w.put(L::plan::slot_rate_bps, plan.slot_rate_bps);
  w.put(L::plan::slot_speed_mps, plan.slot_speed_mps);
  w.put(L::plan::slot_relay_power_w, plan.slot_relay_power_w);
  std::vector<double> snr_db(plan.slot_snr.size());
  for (std::size_t i = 0; i < snr_db.size(); ++i) {
    snr_db[i] = plan.served_gn[i] >= 0 ? linear_to_db(plan.slot_snr[i]) : std::nan("");
  }
  w.put(L::plan::slot_snr_db, snr_db);
  w.put(L::plan::gn_bits, to_vector(plan.gn_bits));
  if (sizes.c > 0) {
    w.put(L::plan::n_sweep_slots,
          std::vector<std::int32_t>(plan.n_sweep_slots.begin(), plan.n_sweep_slots.end()));
    w.put(L::plan::n_sweep_r_min_bits, plan.n_sweep_r_min_bits);
  }
  if (sizes.i > 0) w.put(L::plan::iterations_r_min_bits, plan.iterations_r_min_bits);
  w.put(L::plan_attr::slots, i64(n));
  w.put(L::plan_attr::slot_s, plan.slot_s);
  w.put(L::plan_attr::r_min_bits, ps.r_min_bits);
  w.put(L::plan_attr::energy_j, ps.energy_j);
  w.put(L::plan_attr::algorithm, ps.algorithm);
  w.put(L::plan_attr::schedule, ps.schedule);
  w.put(L::plan_attr::schedule_status, ps.schedule_status);
  w.put(L::plan_attr::schedule_bound_bits, ps.schedule_bound_bits);
  w.put(L::plan_attr::schedule_gap, ps.schedule_gap);
  w.put(L::plan_attr::termination, ps.termination);
  w.put(L::plan_attr::iterations, i64(ps.iterations));
  w.put(L::plan_attr::min_slots, i64(ps.min_slots));
  w.put(L::plan_attr::max_slots, i64(ps.max_slots));
  w.put(L::plan_attr::wall_time_s, ps.wall_time_s);

  const Trace& tr = r.trace;
  w.put(L::sim::time_s, tr.time_s);
  w.put(L::sim::position_m, flatten(tr.position_m));
  w.put(L::sim::velocity_mps, flatten(tr.velocity_mps));
  w.put(L::sim::reference_position_m, flatten(tr.reference_position_m));
  w.put(L::sim::power_w, tr.power_w);
  w.put(L::sim::energy_j, tr.energy_j);
  if (r.rigid_body) {
    w.put(L::sim::attitude_wxyz, flatten(tr.attitude_wxyz));
    w.put(L::sim::body_rate_radps, flatten(tr.body_rate_radps));
    w.put(L::sim::motor_thrust_n, flatten(tr.motor_thrust_n));
    w.put(L::sim::motor_power_w, flatten(tr.motor_power_w));
    if (r.power_source == "bemt") {
      w.put(L::sim::rotor_speed_radps, flatten(tr.rotor_speed_radps));
      w.put(L::sim::shaft_power_w, tr.shaft_power_w);
      w.put(L::sim::battery_voltage_v, tr.battery_voltage_v);
      w.put(L::sim::battery_current_a, tr.battery_current_a);
      w.put(L::sim::state_of_charge, tr.state_of_charge);
    }
  }
  w.put(L::sim_attr::outcome, std::string(physics::to_string(r.outcome)));
  w.put(L::sim_attr::outcome_time_s, r.outcome_time_s);
  w.put(L::sim_attr::crash_cause, std::string(physics::to_string(r.crash_cause)));
  w.put(L::sim_attr::power_source, r.power_source);
  w.put(L::sim_attr::vehicle, r.vehicle);
  w.put(L::sim_attr::takeoff_landing_energy_j, r.takeoff_landing_energy_j);
  w.put(L::sim_attr::engine, r.engine);
  w.put(L::sim_attr::steps, i64(r.steps));
  w.put(L::sim_attr::flight_time_s, r.flight_time_s);
  w.put(L::sim_attr::energy_j, r.flown_energy_j);
  w.put(L::sim_attr::battery_j, r.battery_j);
  if (r.battery_depleted_at_s >= 0) {
    w.put(L::sim_attr::battery_depleted_at_s, r.battery_depleted_at_s);
  }

  // Physics-vs-model energy, slot by slot: what the flight drew against eq. (14) x delta_t.
  std::vector<double> model_j(plan.slot_power_w.size());
  for (std::size_t i = 0; i < model_j.size(); ++i) model_j[i] = plan.slot_power_w[i] * plan.slot_s;
  w.put(L::validation::slot_energy_sim_j, r.slot_energy_flown_j);
  w.put(L::validation::slot_energy_model_j, model_j);
  w.put(L::validation_attr::energy_sim_j, r.flown_energy_j);
  w.put(L::validation_attr::energy_model_j, ps.energy_j);
  w.put(L::validation_attr::rel_error,
        ps.energy_j > 0 ? (r.flown_energy_j - ps.energy_j) / ps.energy_j : 0.0);
  w.put(L::validation_attr::power_model, r.power_model);

  w.put(L::radio::served_gn, std::vector<std::int32_t>(tr.served_gn.begin(), tr.served_gn.end()));
  w.put(L::gn_id_attr::radio_index_base, i64(0));
  w.put(L::gn_id_attr::radio_idle, i64(-1));
  w.put(L::radio::snr_db, tr.snr_db);
  w.put(L::radio::rate_bps, tr.rate_bps);
  w.put(L::radio::relay_power_w, tr.relay_power_w);
  w.put(L::radio::gn_bits, to_vector(r.flown_gn_bits));
  w.put(L::radio_attr::r_min_bits, r.flown_r_min_bits);
  if (r.radio_v2) {
    w.put(L::radio::theta_in_rad, tr.theta_in_rad);
    w.put(L::radio::theta_out_rad, tr.theta_out_rad);
    w.put(L::radio::gain_in, tr.gain_in);
    w.put(L::radio::gain_out, tr.gain_out);
    w.put(L::radio::array_factor, tr.array_factor);
    w.put(L::radio::hop1_gain, tr.hop1_gain);
    w.put(L::radio::hop2_gain, tr.hop2_gain);
    std::vector<double> planned_db(n), flown_db(n), planned_bits(n);
    for (std::size_t i = 0; i < n; ++i) {
      const bool idle = plan.served_gn[i] < 0;
      planned_db[i] = idle ? std::nan("") : linear_to_db(plan.slot_snr[i]);
      flown_db[i] = idle ? std::nan("") : linear_to_db(r.slot_snr_flown[i]);
      planned_bits[i] = plan.slot_rate_bps[i] * plan.slot_s;
    }
    w.put(L::radio::slot_snr_planned_db, planned_db);
    w.put(L::radio::slot_snr_flown_db, flown_db);
    w.put(L::radio::slot_bits_planned, planned_bits);
    w.put(L::radio::slot_bits_flown, r.slot_bits_flown);
    w.put(L::radio_attr::attitude_aware, i64(r.attitude_aware ? 1 : 0));
    w.put(L::radio_attr::channel, r.channel);
    w.put(L::radio_attr::phase_tracking, r.phase_tracking);
    w.put(L::radio_attr::channel_seed, i64(r.channel_seed));
  }
  h5.commit();
}

namespace {

bool is_run_log(const H5Reader& rd) {
  const auto has = [&](const L::Entry& e) {
    return rd.has_attr(std::string(e.object), std::string(e.name));
  };
  return has(L::root_attr::skyrelay_version) && has(L::plan_attr::r_min_bits);
}

std::string attr_str(const H5Reader& rd, const L::Entry& e) {
  return rd.attr_string(std::string(e.object), std::string(e.name));
}
double attr_f64(const H5Reader& rd, const L::Entry& e) {
  return rd.attr_double(std::string(e.object), std::string(e.name));
}
std::int64_t attr_i64(const H5Reader& rd, const L::Entry& e) {
  return rd.attr_int(std::string(e.object), std::string(e.name));
}

/// Every dataset of the file, depth first in name order.
void walk_datasets(const H5Reader& rd, const std::string& group,
                   const std::function<void(const std::string&)>& visit) {
  for (const std::string& name : rd.list(group)) {
    std::string path = group == "/" ? "/" : group + "/";
    path += name;
    if (rd.is_group(path)) {
      walk_datasets(rd, path, visit);
    } else {
      visit(path);
    }
  }
}

std::string optional_attr(const H5Reader& rd, const std::string& path, const char* name) {
  return rd.has_attr(path, name) ? rd.attr_string(path, name) : std::string();
}

}  // namespace

std::string describe_log(const std::filesystem::path& file) {
  const H5Reader rd(file);
  std::ostringstream o;
  o << file.string() << "\n";
  if (is_run_log(rd)) {
    o << std::fixed << std::setprecision(3);
    o << "  skyrelay " << attr_str(rd, L::root_attr::skyrelay_version) << ", seed "
      << attr_i64(rd, L::root_attr::seed) << ", payload " << attr_str(rd, L::root_attr::payload)
      << ", engine " << attr_str(rd, L::root_attr::engine) << "\n";
    o << "  plan   " << attr_str(rd, L::plan_attr::algorithm) << " / "
      << attr_str(rd, L::plan_attr::schedule)
      << " schedule, N = " << attr_i64(rd, L::plan_attr::slots) << " slots of "
      << attr_f64(rd, L::plan_attr::slot_s) << " s\n";
    o << "  r_min  planned " << attr_f64(rd, L::plan_attr::r_min_bits) / 1e6 << " Mbit, flown "
      << attr_f64(rd, L::radio_attr::r_min_bits) / 1e6 << " Mbit\n";
    o << std::setprecision(1);
    o << "  energy planned " << attr_f64(rd, L::plan_attr::energy_j) / 1e3 << " kJ, flown "
      << attr_f64(rd, L::sim_attr::energy_j) / 1e3 << " kJ of "
      << attr_f64(rd, L::sim_attr::battery_j) / 1e3 << " kJ; flight "
      << attr_f64(rd, L::sim_attr::flight_time_s) << " s\n";
  }
  walk_datasets(rd, "/", [&](const std::string& path) {
    o << "  " << std::left << std::setw(34) << path << " (";
    const auto d = rd.dims(path);
    for (std::size_t i = 0; i < d.size(); ++i) o << (i ? ", " : "") << d[i];
    o << ")";
    if (const std::string units = optional_attr(rd, path, "units"); !units.empty()) {
      o << " [" << units << "]";
    }
    if (const std::string text = optional_attr(rd, path, "description"); !text.empty()) {
      o << " " << text;
    }
    o << "\n";
  });
  return o.str();
}

std::string describe_log_json(const std::filesystem::path& file) {
  const H5Reader rd(file);
  nlohmann::ordered_json j;
  j["file"] = file.string();
  const bool run_log = is_run_log(rd);
  j["run_log"] = run_log;
  if (run_log) {
    // Every attribute of the layout the log holds, by its layout key; the scenario YAML
    // under "scenario" as text.
    nlohmann::ordered_json attrs = nlohmann::ordered_json::object();
    for (const L::Entry* e : L::entries()) {
      if (!e->is_attribute()) continue;
      if (!rd.has_attr(std::string(e->object), std::string(e->name))) continue;
      switch (e->type) {
        case L::Type::f64: {
          const double v = attr_f64(rd, *e);
          attrs[std::string(e->key)] = std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr;
          break;
        }
        case L::Type::i32:
        case L::Type::i64:
          attrs[std::string(e->key)] = attr_i64(rd, *e);
          break;
        case L::Type::str:
          attrs[std::string(e->key)] = attr_str(rd, *e);
          break;
      }
    }
    j["attributes"] = attrs;
  }
  nlohmann::ordered_json datasets = nlohmann::ordered_json::array();
  walk_datasets(rd, "/", [&](const std::string& path) {
    nlohmann::ordered_json d;
    d["path"] = path;
    d["shape"] = rd.dims(path);
    d["units"] = optional_attr(rd, path, "units");
    d["description"] = optional_attr(rd, path, "description");
    datasets.push_back(d);
  });
  j["datasets"] = datasets;
  return j.dump(2);
}

}  // namespace skyrelay::cosim
