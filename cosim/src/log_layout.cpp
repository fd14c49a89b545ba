#include "skyrelay/cosim/log_layout.hpp"

#include <array>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "skyrelay/common/json_text.hpp"
#include "skyrelay/cosim/h5.hpp"

namespace skyrelay::cosim::run_log {

std::string_view to_string(Type t) {
  switch (t) {
    case Type::f64:
      return "f64";
    case Type::i32:
      return "i32";
    case Type::i64:
      return "i64";
    case Type::str:
      return "str";
  }
  return "?";
}

std::string_view to_string(Presence p) {
  switch (p) {
    case Presence::always:
      return "always";
    case Presence::rigid_body:
      return "rigid_body";
    case Presence::bemt:
      return "bemt";
    case Presence::battery_depleted:
      return "battery_depleted";
    case Presence::n_search:
      return "n_search";
    case Presence::outer_iterations:
      return "outer_iterations";
    case Presence::radio_v2:
      return "radio_v2";
    case Presence::replans:
      return "replans";
  }
  return "?";
}

namespace {

std::string_view presence_meaning(Presence p) {
  switch (p) {
    case Presence::always:
      return "every run log";
    case Presence::rigid_body:
      return "physics.engine: bullet (the rigid-body flight)";
    case Presence::bemt:
      return "the rigid body with physics.power: bemt";
    case Presence::battery_depleted:
      return "the battery emptied before the plan ended";
    case Presence::n_search:
      return "the planner searched over the slot count N";
    case Presence::outer_iterations:
      return "the planner logged its outer iterations (Algorithm 1)";
    case Presence::radio_v2:
      return "radio.attitude_aware, or radio.channel other than free_space";
    case Presence::replans:
      return "planner.replan_every_slots > 0 and the flight reached a replanning slot";
  }
  return "?";
}

// Writing order: the writer follows it, so a log lists its objects in this order.
constexpr std::array kEntries{
    &root_attr::skyrelay_version,
    &root_attr::layout_version,
    &root_attr::conventions,
    &root_attr::scenario,
    &root_attr::seed,
    &root_attr::payload,
    &root_attr::engine,
    &scenario::gn_position_m,
    &scenario::bs_position_m,
    &scenario_attr::area_side_m,
    &scenario_attr::altitude_m,
    &scenario_attr::payload,
    &scenario_attr::payload_size,
    &plan::position_m,
    &plan::served_gn,
    &gn_id_attr::plan_index_base,
    &gn_id_attr::plan_idle,
    &plan::slot_power_w,
    &plan::slot_rate_bps,
    &plan::slot_speed_mps,
    &plan::slot_relay_power_w,
    &plan::slot_snr_db,
    &plan::gn_bits,
    &plan::n_sweep_slots,
    &plan::n_sweep_r_min_bits,
    &plan::iterations_r_min_bits,
    &plan_attr::slots,
    &plan_attr::slot_s,
    &plan_attr::r_min_bits,
    &plan_attr::energy_j,
    &plan_attr::algorithm,
    &plan_attr::schedule,
    &plan_attr::schedule_status,
    &plan_attr::schedule_bound_bits,
    &plan_attr::schedule_gap,
    &plan_attr::termination,
    &plan_attr::iterations,
    &plan_attr::min_slots,
    &plan_attr::max_slots,
    &plan_attr::wall_time_s,
    &replans::first_slot,
    &replans::time_s,
    &replans::delivered_bits,
    &replans::energy_left_j,
    &replans::scale,
    &replans::r_min_bits,
    &replans::stale_r_min_bits,
    &replans::remaining_energy_j,
    &replans::served_gn,
    &gn_id_attr::replans_index_base,
    &gn_id_attr::replans_idle,
    &replans_attr::every_slots,
    &replans_attr::initial_r_min_bits,
    &replans_attr::initial_energy_j,
    &sim::time_s,
    &sim::position_m,
    &sim::velocity_mps,
    &sim::reference_position_m,
    &sim::power_w,
    &sim::energy_j,
    &sim::attitude_wxyz,
    &sim::body_rate_radps,
    &sim::motor_thrust_n,
    &sim::motor_power_w,
    &sim::rotor_speed_radps,
    &sim::shaft_power_w,
    &sim::battery_voltage_v,
    &sim::battery_current_a,
    &sim::state_of_charge,
    &sim_attr::outcome,
    &sim_attr::outcome_time_s,
    &sim_attr::crash_cause,
    &sim_attr::failsafe_action,
    &sim_attr::failsafe_low_s,
    &sim_attr::failsafe_critical_s,
    &sim_attr::failsafe_emergency_s,
    &sim_attr::power_source,
    &sim_attr::vehicle,
    &sim_attr::takeoff_landing_energy_j,
    &sim_attr::engine,
    &sim_attr::steps,
    &sim_attr::flight_time_s,
    &sim_attr::energy_j,
    &sim_attr::battery_j,
    &sim_attr::battery_depleted_at_s,
    &validation::slot_energy_sim_j,
    &validation::slot_energy_model_j,
    &validation_attr::energy_sim_j,
    &validation_attr::energy_model_j,
    &validation_attr::rel_error,
    &validation_attr::power_model,
    &validation_attr::slot_energy_drawn_j,
    &validation_attr::energy_paper_j,
    &validation_attr::rel_error_paper,
    &validation_attr::energy_kinematic_j,
    &validation_attr::rel_error_kinematic,
    &validation_attr::energy_zeng_j,
    &validation_attr::rel_error_zeng,
    &validation_attr::energy_physics_j,
    &validation_attr::rel_error_physics,
    &radio::served_gn,
    &gn_id_attr::radio_index_base,
    &gn_id_attr::radio_idle,
    &radio::snr_db,
    &radio::rate_bps,
    &radio::relay_power_w,
    &radio::gn_bits,
    &radio_attr::r_min_bits,
    &radio::theta_in_rad,
    &radio::theta_out_rad,
    &radio::gain_in,
    &radio::gain_out,
    &radio::array_factor,
    &radio::hop1_gain,
    &radio::hop2_gain,
    &radio::slot_snr_planned_db,
    &radio::slot_snr_flown_db,
    &radio::slot_bits_planned,
    &radio::slot_bits_flown,
    &radio_attr::attitude_aware,
    &radio_attr::channel,
    &radio_attr::phase_tracking,
    &radio_attr::channel_seed,
};

constexpr std::string_view kConventions =
    "Arrays are row-major (C order): a dataset of shape (T,3) is T rows of x, y, z; MATLAB's "
    "h5read returns the transpose (3 x T), tools/matlab/read_run.m turns it back. Positions are "
    "in the world frame: x and y on the ground, z up, metres. Units are SI and in each dataset's "
    "`units` attribute, with a `description`. GN ids (/plan/served_gn, /radio/served_gn) are "
    "0-based rows of /scenario/gn_position_m and -1 means idle (attributes index_base = 0, "
    "idle = -1). Every series of /sim and /radio has /sim/time_s as the dimension scale of its "
    "first dimension. No value is NaN or Inf: where a value is missing (an idle sample or slot) "
    "a dataset holds -9999 and says so in its `_FillValue` attribute. The layout of every "
    "entry: `skyrelay info --layout`.";

static_assert(kMissingValue == -9999.0, "kConventions states the fill value");

}  // namespace

std::string Entry::where() const {
  std::string out(object);
  if (is_attribute()) {
    out += '@';
    out += name;
  }
  return out;
}

std::vector<std::string_view> shape_dims(std::string_view shape) {
  std::vector<std::string_view> out;
  while (!shape.empty()) {
    const std::size_t comma = shape.find(',');
    out.push_back(shape.substr(0, comma));
    shape = comma == std::string_view::npos ? std::string_view{} : shape.substr(comma + 1);
  }
  return out;
}

std::span<const Entry* const> entries() {
  return kEntries;
}

const Entry& entry(std::string_view key) {
  for (const Entry* e : kEntries) {
    if (e->key == key) return *e;
  }
  std::string msg = "run log layout: no entry ";
  msg += key;
  throw std::out_of_range(msg);
}

std::string_view conventions_text() {
  return kConventions;
}

std::string layout_json() {
  nlohmann::ordered_json j;
  j["layout_version"] = kLayoutVersion;
  j["conventions"] = kConventions;
  j["sizes"] = {{"T", "logged samples (physics.log_rate_hz)"},
                {"N", "slots of the plan"},
                {"K", "ground nodes"},
                {"C", "candidate slot counts of the N search"},
                {"I", "outer iterations of the planner"},
                {"R", "in-flight replans (planner.replan_every_slots)"}};
  nlohmann::ordered_json presence = nlohmann::ordered_json::object();
  for (Presence p :
       {Presence::always, Presence::rigid_body, Presence::bemt, Presence::battery_depleted,
        Presence::n_search, Presence::outer_iterations, Presence::radio_v2, Presence::replans}) {
    presence[std::string(to_string(p))] = presence_meaning(p);
  }
  j["presence"] = presence;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Entry* e : kEntries) {
    nlohmann::ordered_json o;
    o["key"] = e->key;
    o["path"] = e->object;
    o["attribute"] = e->is_attribute() ? nlohmann::ordered_json(e->name) : nullptr;
    o["type"] = to_string(e->type);
    nlohmann::ordered_json shape = nlohmann::ordered_json::array();
    for (const std::string_view dim : shape_dims(e->shape)) {
      if (!dim.empty() && dim.front() >= '0' && dim.front() <= '9') {
        shape.push_back(std::stoi(std::string(dim)));
      } else {
        shape.push_back(dim);
      }
    }
    o["shape"] = shape;
    o["units"] = e->units;
    o["description"] = e->description;
    o["presence"] = to_string(e->presence);
    o["missing_when_idle"] = e->missing_when_idle;
    list.push_back(o);
  }
  j["entries"] = list;
  return json_text(j, 2) + "\n";
}

}  // namespace skyrelay::cosim::run_log
