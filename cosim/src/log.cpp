#include "skyrelay/cosim/log.hpp"

#include <cmath>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <sstream>
#include <stdexcept>

#include "log_read.hpp"
#include "skyrelay/common/json_text.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log_layout.hpp"

namespace skyrelay::cosim {

namespace L = run_log;

namespace {

/// The /validation attributes of each analytic model's price of the flown plan.
struct ModelEnergyEntries {
  planner::PowerModelKind model;
  const L::Entry* energy_j;
  const L::Entry* rel_error;
};
constexpr ModelEnergyEntries kModelEnergyEntries[] = {
    {planner::PowerModelKind::paper, &L::validation_attr::energy_paper_j,
     &L::validation_attr::rel_error_paper},
    {planner::PowerModelKind::kinematic, &L::validation_attr::energy_kinematic_j,
     &L::validation_attr::rel_error_kinematic},
    {planner::PowerModelKind::zeng, &L::validation_attr::energy_zeng_j,
     &L::validation_attr::rel_error_zeng},
    {planner::PowerModelKind::physics, &L::validation_attr::energy_physics_j,
     &L::validation_attr::rel_error_physics}};

/// The log's sizes, by the symbols of the layout's shapes.
struct Sizes {
  std::uint64_t t = 0, n = 0, k = 0, c = 0, i = 0, r = 0;

  std::uint64_t of(std::string_view symbol) const {
    if (symbol == "T") return t;
    if (symbol == "N") return n;
    if (symbol == "K") return k;
    if (symbol == "C") return c;
    if (symbol == "I") return i;
    if (symbol == "R") return r;
    return std::stoull(std::string(symbol));
  }

  std::vector<std::uint64_t> dims(std::string_view shape) const {
    std::vector<std::uint64_t> out;
    for (const std::string_view d : L::shape_dims(shape)) out.push_back(of(d));
    return out;
  }
};

Sizes plan_sizes(const planner::Plan& plan) {
  Sizes s;
  s.n = plan.position_m.size();
  s.k = static_cast<std::uint64_t>(plan.gn_bits.size());
  s.c = plan.n_sweep_slots.size();
  s.i = plan.iterations_r_min_bits.size();
  return s;
}

// Vectors of fixed-size rows are contiguous doubles: viewed, not copied.
static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
static_assert(sizeof(Eigen::Vector4d) == 4 * sizeof(double));
static_assert(sizeof(std::array<double, 4>) == 4 * sizeof(double));
static_assert(sizeof(int) == sizeof(std::int32_t));

template <class Row>
std::span<const double> rows(const std::vector<Row>& v) {
  constexpr std::size_t cols = sizeof(Row) / sizeof(double);
  return {v.empty() ? nullptr : reinterpret_cast<const double*>(v.data()), cols * v.size()};
}
std::span<const std::int32_t> ints(const std::vector<int>& v) {
  return {reinterpret_cast<const std::int32_t*>(v.data()), v.size()};
}
std::span<const double> values(const Eigen::VectorXd& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}

/// Hands entries to a visitor with their dims and checks each entry's type and kind, so
/// what is emitted cannot disagree with the layout.
class Emitter {
 public:
  Emitter(RunLogVisitor& v, const Sizes& sizes) : v_(v), sizes_(sizes) {}

  /// Data living in the record.
  void view(const L::Entry& e, std::span<const double> data) { numbers(e, data, true); }
  void view(const L::Entry& e, std::span<const std::int32_t> data) {
    check(e, L::Type::i32, false);
    v_.dataset(e, data, sizes_.dims(e.shape), true);
  }
  /// Data computed for the log.
  void copy(const L::Entry& e, const std::vector<double>& data) { numbers(e, data, false); }
  void copy_ints(const L::Entry& e, const std::vector<int>& data) {
    check(e, L::Type::i32, false);
    v_.dataset(e, ints(data), sizes_.dims(e.shape), false);
  }
  void put(const L::Entry& e, double value) {
    check(e, L::Type::f64, true);
    v_.attribute(e, value);
  }
  void put(const L::Entry& e, std::int64_t value) {
    check(e, L::Type::i64, true);
    v_.attribute(e, value);
  }
  void put(const L::Entry& e, const std::string& value) {
    check(e, L::Type::str, true);
    v_.attribute(e, value);
  }

 private:
  void numbers(const L::Entry& e, std::span<const double> data, bool in_record) {
    check(e, L::Type::f64, false);
    v_.dataset(e, data, sizes_.dims(e.shape), in_record);
  }
  static void check(const L::Entry& e, L::Type type, bool attribute) {
    if (e.type != type || e.is_attribute() != attribute) {
      throw std::logic_error("run log: " + e.where() + " emitted with the wrong type or kind");
    }
  }

  RunLogVisitor& v_;
  Sizes sizes_;
};

std::int64_t i64(std::int64_t v) {
  return v;
}

std::vector<double> slot_snr_db(const std::vector<double>& snr, const std::vector<int>& served) {
  std::vector<double> out(snr.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = served[i] >= 0 ? linear_to_db(snr[i]) : std::nan("");
  }
  return out;
}

void emit_plan(const planner::Plan& plan, Emitter& w) {
  const planner::PlanSummary& ps = plan.summary;
  w.view(L::plan::position_m, rows(plan.position_m));
  w.view(L::plan::served_gn, ints(plan.served_gn));
  w.put(L::gn_id_attr::plan_index_base, i64(0));
  w.put(L::gn_id_attr::plan_idle, i64(-1));
  w.view(L::plan::slot_power_w, plan.slot_power_w);
  w.view(L::plan::slot_rate_bps, plan.slot_rate_bps);
  w.view(L::plan::slot_speed_mps, plan.slot_speed_mps);
  w.view(L::plan::slot_relay_power_w, plan.slot_relay_power_w);
  w.copy(L::plan::slot_snr_db, slot_snr_db(plan.slot_snr, plan.served_gn));
  w.view(L::plan::gn_bits, values(plan.gn_bits));
  if (!plan.n_sweep_slots.empty()) {
    w.view(L::plan::n_sweep_slots, ints(plan.n_sweep_slots));
    w.view(L::plan::n_sweep_r_min_bits, plan.n_sweep_r_min_bits);
  }
  if (!plan.iterations_r_min_bits.empty()) {
    w.view(L::plan::iterations_r_min_bits, plan.iterations_r_min_bits);
  }
  w.put(L::plan_attr::slots, i64(static_cast<std::int64_t>(plan.position_m.size())));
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
}

// /plan/replans: one row per in-flight replan.
void emit_replans(const RunRecord& r, Emitter& w) {
  if (r.replans.empty()) return;
  std::vector<int> first_slot, served;
  std::vector<double> time_s, delivered, energy_left, scale, r_min, stale, remaining;
  for (const ReplanRecord& rp : r.replans) {
    first_slot.push_back(rp.first_slot);
    time_s.push_back(rp.time_s);
    delivered.insert(delivered.end(), rp.delivered_bits.data(),
                     rp.delivered_bits.data() + rp.delivered_bits.size());
    energy_left.push_back(rp.energy_left_j);
    scale.push_back(rp.scale);
    r_min.push_back(rp.r_min_bits);
    stale.push_back(rp.stale_r_min_bits);
    remaining.push_back(rp.remaining_energy_j);
    served.insert(served.end(), rp.served_gn.begin(), rp.served_gn.end());
  }
  w.copy_ints(L::replans::first_slot, first_slot);
  w.copy(L::replans::time_s, time_s);
  w.copy(L::replans::delivered_bits, delivered);
  w.copy(L::replans::energy_left_j, energy_left);
  w.copy(L::replans::scale, scale);
  w.copy(L::replans::r_min_bits, r_min);
  w.copy(L::replans::stale_r_min_bits, stale);
  w.copy(L::replans::remaining_energy_j, remaining);
  w.copy_ints(L::replans::served_gn, served);
  w.put(L::gn_id_attr::replans_index_base, i64(0));
  w.put(L::gn_id_attr::replans_idle, i64(-1));
  w.put(L::replans_attr::every_slots, i64(r.replan_every_slots));
  w.put(L::replans_attr::initial_r_min_bits, r.initial_r_min_bits);
  w.put(L::replans_attr::initial_energy_j, r.initial_energy_j);
}

/// The HDF5 visitor: dims, units and description from the layout; every series (shape
/// "T,...") gets /sim/time_s as the dimension scale of dim 0.
class H5LogVisitor final : public RunLogVisitor {
 public:
  explicit H5LogVisitor(H5Writer& w) : w_(w) {}

  void dataset(const L::Entry& e, std::span<const double> data,
               const std::vector<std::uint64_t>& dims, bool) override {
    w_.write(e.path(), data, spec(e, dims));
    scale(e);
  }
  void dataset(const L::Entry& e, std::span<const std::int32_t> data,
               const std::vector<std::uint64_t>& dims, bool) override {
    w_.write(e.path(), data, spec(e, dims));
    scale(e);
  }
  void attribute(const L::Entry& e, double value) override {
    w_.attr(e.path(), std::string(e.name), value);
  }
  void attribute(const L::Entry& e, std::int64_t value) override {
    w_.attr(e.path(), std::string(e.name), value);
  }
  void attribute(const L::Entry& e, const std::string& value) override {
    w_.attr(e.path(), std::string(e.name), value);
  }

 private:
  static DatasetSpec spec(const L::Entry& e, const std::vector<std::uint64_t>& dims) {
    DatasetSpec s;
    s.dims = dims;
    s.units = e.units;
    s.description = e.description;
    s.time_series = e.shape.front() == 'T';
    s.missing_allowed = e.missing_when_idle;
    return s;
  }
  void scale(const L::Entry& e) {
    if (e.shape.front() == 'T' && &e != &L::sim::time_s) {
      w_.attach_scale(e.path(), 0, L::sim::time_s.path());
    }
  }

  H5Writer& w_;
};

}  // namespace

const char* version() {
  return SKYRELAY_VERSION;
}

void visit_plan_log(const planner::Plan& plan, RunLogVisitor& visitor) {
  Emitter w(visitor, plan_sizes(plan));
  emit_plan(plan, w);
}

void visit_run_log(const RunRecord& r, RunLogVisitor& visitor) {
  const planner::Plan& plan = r.plan;
  const planner::PlanSummary& ps = plan.summary;
  Sizes sizes = plan_sizes(plan);
  sizes.k = r.gn_world_m.size();
  sizes.t = r.trace.time_s.size();
  sizes.r = r.replans.size();
  const std::size_t n = sizes.n;
  Emitter w(visitor, sizes);

  w.put(L::root_attr::skyrelay_version, std::string(version()));
  w.put(L::root_attr::layout_version, i64(L::kLayoutVersion));
  w.put(L::root_attr::conventions, std::string(L::conventions_text()));
  w.put(L::root_attr::scenario, r.scenario_yaml);
  w.put(L::root_attr::seed, i64(static_cast<std::int64_t>(r.seed)));
  w.put(L::root_attr::payload, r.payload);
  w.put(L::root_attr::engine, r.engine);

  w.view(L::scenario::gn_position_m, rows(r.gn_world_m));
  w.copy(L::scenario::bs_position_m, {r.bs_world_m.x(), r.bs_world_m.y(), r.bs_world_m.z()});
  w.put(L::scenario_attr::area_side_m, r.area_side_m);
  w.put(L::scenario_attr::altitude_m, r.altitude_m);
  w.put(L::scenario_attr::payload, r.payload);
  w.put(L::scenario_attr::payload_size, i64(r.payload_size));

  emit_plan(plan, w);
  emit_replans(r, w);

  const Trace& tr = r.trace;
  w.view(L::sim::time_s, tr.time_s);
  w.view(L::sim::position_m, rows(tr.position_m));
  w.view(L::sim::velocity_mps, rows(tr.velocity_mps));
  w.view(L::sim::reference_position_m, rows(tr.reference_position_m));
  w.view(L::sim::power_w, tr.power_w);
  w.view(L::sim::energy_j, tr.energy_j);
  if (r.rigid_body) {
    w.view(L::sim::attitude_wxyz, rows(tr.attitude_wxyz));
    w.view(L::sim::body_rate_radps, rows(tr.body_rate_radps));
    w.view(L::sim::motor_thrust_n, rows(tr.motor_thrust_n));
    w.view(L::sim::motor_power_w, rows(tr.motor_power_w));
    if (r.power_source == "bemt") {
      w.view(L::sim::rotor_speed_radps, rows(tr.rotor_speed_radps));
      w.view(L::sim::shaft_power_w, tr.shaft_power_w);
      w.view(L::sim::battery_voltage_v, tr.battery_voltage_v);
      w.view(L::sim::battery_current_a, tr.battery_current_a);
      w.view(L::sim::state_of_charge, tr.state_of_charge);
    }
  }
  w.put(L::sim_attr::outcome, std::string(physics::to_string(r.outcome)));
  w.put(L::sim_attr::outcome_time_s, r.outcome_time_s);
  w.put(L::sim_attr::crash_cause, std::string(physics::to_string(r.crash_cause)));
  w.put(L::sim_attr::failsafe_action, r.failsafe_action);
  w.put(L::sim_attr::failsafe_low_s, r.failsafe_low_s);
  w.put(L::sim_attr::failsafe_critical_s, r.failsafe_critical_s);
  w.put(L::sim_attr::failsafe_emergency_s, r.failsafe_emergency_s);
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
  w.view(L::validation::slot_energy_sim_j, r.slot_energy_flown_j);
  w.copy(L::validation::slot_energy_model_j, model_j);
  w.put(L::validation_attr::energy_sim_j, r.flown_energy_j);
  w.put(L::validation_attr::energy_model_j, ps.energy_j);
  w.put(L::validation_attr::rel_error,
        ps.energy_j > 0 ? (r.flown_energy_j - ps.energy_j) / ps.energy_j : 0.0);
  w.put(L::validation_attr::power_model, r.power_model);
  w.put(L::validation_attr::slot_energy_drawn_j, r.slot_energy_drawn_j);
  for (const ModelEnergy& m : r.model_energies) {
    for (const ModelEnergyEntries& e : kModelEnergyEntries) {
      if (e.model != m.model) continue;
      w.put(*e.energy_j, m.energy_j);
      w.put(*e.rel_error, m.rel_error);
    }
  }

  w.view(L::radio::served_gn, ints(tr.served_gn));
  w.put(L::gn_id_attr::radio_index_base, i64(0));
  w.put(L::gn_id_attr::radio_idle, i64(-1));
  w.view(L::radio::snr_db, tr.snr_db);
  w.view(L::radio::rate_bps, tr.rate_bps);
  w.view(L::radio::relay_power_w, tr.relay_power_w);
  w.view(L::radio::gn_bits, values(r.flown_gn_bits));
  w.put(L::radio_attr::r_min_bits, r.flown_r_min_bits);
  if (r.radio_v2) {
    w.view(L::radio::theta_in_rad, tr.theta_in_rad);
    w.view(L::radio::theta_out_rad, tr.theta_out_rad);
    w.view(L::radio::gain_in, tr.gain_in);
    w.view(L::radio::gain_out, tr.gain_out);
    w.view(L::radio::array_factor, tr.array_factor);
    w.view(L::radio::hop1_gain, tr.hop1_gain);
    w.view(L::radio::hop2_gain, tr.hop2_gain);
    std::vector<double> planned_bits(n);
    for (std::size_t i = 0; i < n; ++i) planned_bits[i] = plan.slot_rate_bps[i] * plan.slot_s;
    w.copy(L::radio::slot_snr_planned_db, slot_snr_db(plan.slot_snr, plan.served_gn));
    w.copy(L::radio::slot_snr_flown_db, slot_snr_db(r.slot_snr_flown, plan.served_gn));
    w.copy(L::radio::slot_bits_planned, planned_bits);
    w.view(L::radio::slot_bits_flown, r.slot_bits_flown);
    w.put(L::radio_attr::attitude_aware, i64(r.attitude_aware ? 1 : 0));
    w.put(L::radio_attr::channel, r.channel);
    w.put(L::radio_attr::phase_tracking, r.phase_tracking);
    w.put(L::radio_attr::channel_seed, i64(static_cast<std::int64_t>(r.channel_seed)));
  }
}

void write_run_log(const std::filesystem::path& file, const RunRecord& r) {
  H5Writer h5(file);
  H5LogVisitor v(h5);
  visit_run_log(r, v);
  h5.commit();
}

namespace {

bool is_run_log(const H5Reader& rd) {
  const auto has = [&](const L::Entry& e) {
    return rd.has_attr(std::string(e.object), std::string(e.name));
  };
  return has(L::root_attr::skyrelay_version) && has(L::plan_attr::r_min_bits);
}

using detail::attr_double;
using detail::attr_int;
using detail::attr_string;

/// Groups nested deeper than this are refused (a run log nests two).
constexpr int kMaxGroupDepth = 32;

void walk_group(const H5Reader& rd, const std::string& file, const std::string& group, int depth,
                std::set<std::string>& groups_seen,
                const std::function<void(const std::string&)>& visit) {
  if (depth > kMaxGroupDepth) {
    throw H5Error(file + ": " + group + ": groups nested deeper than " +
                  std::to_string(kMaxGroupDepth));
  }
  for (const std::string& name : rd.list(group)) {
    std::string path = group == "/" ? "/" : group + "/";
    path += name;
    if (rd.is_group(path)) {
      // A group met again (linked into itself or an ancestor, or a member named "."):
      // its contents are listed once, so a cycle of hard links ends.
      if (groups_seen.insert(rd.object_id(path)).second) {
        walk_group(rd, file, path, depth + 1, groups_seen, visit);
      }
    } else {
      visit(path);
    }
  }
}

/// Every dataset of the file, depth first in name order; every group once.
void walk_datasets(const H5Reader& rd, const std::string& file,
                   const std::function<void(const std::string&)>& visit) {
  std::set<std::string> groups_seen = {rd.object_id("/")};
  walk_group(rd, file, "/", 0, groups_seen, visit);
}

std::string optional_attr(const H5Reader& rd, const std::string& path, const char* name) {
  return rd.has_attr(path, name) ? rd.attr_string(path, name) : std::string();
}

}  // namespace

static std::string describe_text(const std::filesystem::path& file) {
  const H5Reader rd(file);
  std::ostringstream o;
  o << file.string() << "\n";
  if (is_run_log(rd)) {
    o << std::fixed << std::setprecision(3);
    o << "  skyrelay " << attr_string(rd, L::root_attr::skyrelay_version) << ", seed "
      << attr_int(rd, L::root_attr::seed) << ", payload " << attr_string(rd, L::root_attr::payload)
      << ", engine " << attr_string(rd, L::root_attr::engine) << "\n";
    o << "  plan   " << attr_string(rd, L::plan_attr::algorithm) << " / "
      << attr_string(rd, L::plan_attr::schedule)
      << " schedule, N = " << attr_int(rd, L::plan_attr::slots) << " slots of "
      << attr_double(rd, L::plan_attr::slot_s) << " s\n";
    o << "  r_min  planned " << attr_double(rd, L::plan_attr::r_min_bits) / 1e6 << " Mbit, flown "
      << attr_double(rd, L::radio_attr::r_min_bits) / 1e6 << " Mbit\n";
    o << std::setprecision(1);
    o << "  energy planned " << attr_double(rd, L::plan_attr::energy_j) / 1e3 << " kJ, flown "
      << attr_double(rd, L::sim_attr::energy_j) / 1e3 << " kJ of "
      << attr_double(rd, L::sim_attr::battery_j) / 1e3 << " kJ; flight "
      << attr_double(rd, L::sim_attr::flight_time_s) << " s\n";
    const L::Entry& every = L::replans_attr::every_slots;
    if (rd.has_attr(std::string(every.object), std::string(every.name))) {
      // A damaged log may lack the rows: their count is read like any dataset (H5Error).
      const std::vector<std::uint64_t> rows = rd.dims(L::replans::first_slot.path());
      o << std::setprecision(3) << "  replans " << (rows.empty() ? 0 : rows.front())
        << " in flight, every " << attr_int(rd, every) << " slots; r_min planned first "
        << attr_double(rd, L::replans_attr::initial_r_min_bits) / 1e6 << " Mbit\n";
    }
  }
  walk_datasets(rd, file.string(), [&](const std::string& path) {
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

static std::string describe_json(const std::filesystem::path& file) {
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
          const double v = attr_double(rd, *e);
          attrs[std::string(e->key)] = std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr;
          break;
        }
        case L::Type::i32:
        case L::Type::i64:
          attrs[std::string(e->key)] = attr_int(rd, *e);
          break;
        case L::Type::str:
          attrs[std::string(e->key)] = attr_string(rd, *e);
          break;
      }
    }
    j["attributes"] = attrs;
  }
  nlohmann::ordered_json datasets = nlohmann::ordered_json::array();
  walk_datasets(rd, file.string(), [&](const std::string& path) {
    nlohmann::ordered_json d;
    d["path"] = path;
    d["shape"] = rd.dims(path);
    d["units"] = optional_attr(rd, path, "units");
    d["description"] = optional_attr(rd, path, "description");
    datasets.push_back(d);
  });
  j["datasets"] = datasets;
  // Names and strings of a file not written by skyrelay need not be UTF-8: json_text replaces
  // them by U+FFFD rather than failing.
  return json_text(j, 2);
}

std::string describe_log(const std::filesystem::path& file) {
  return detail::naming_file(file.string(), [&] { return describe_text(file); });
}

std::string describe_log_json(const std::filesystem::path& file) {
  return detail::naming_file(file.string(), [&] { return describe_json(file); });
}

}  // namespace skyrelay::cosim
