#include "skyrelay/cosim/log.hpp"

#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>

#include "flatten.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/h5.hpp"

namespace skyrelay::cosim {
using detail::flatten;

namespace {

using Dims = std::vector<std::uint64_t>;

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}

DatasetSpec series(std::uint64_t rows, std::uint64_t cols, const std::string& units,
                   const std::string& description = {}) {
  DatasetSpec spec;
  spec.dims = cols == 0 ? Dims{rows} : Dims{rows, cols};
  spec.units = units;
  spec.time_series = true;
  spec.description = description;
  return spec;
}

DatasetSpec fixed(Dims dims, const std::string& units, const std::string& description = {}) {
  return {std::move(dims), units, false, description};
}

}  // namespace

const char* version() {
  return SKYRELAY_VERSION;
}

void write_run_log(const std::filesystem::path& file, const RunRecord& r) {
  H5Writer w(file);
  const planner::Plan& plan = r.plan;
  const planner::PlanSummary& ps = plan.summary;
  const auto k = static_cast<std::uint64_t>(r.gn_world_m.size());
  const auto n = static_cast<std::uint64_t>(plan.position_m.size());
  const auto t = static_cast<std::uint64_t>(r.trace.time_s.size());

  w.attr("/", "skyrelay_version", std::string(version()));
  w.attr("/", "scenario", r.scenario_yaml);
  w.attr("/", "seed", static_cast<std::int64_t>(r.seed));
  w.attr("/", "payload", r.payload);
  w.attr("/", "engine", r.engine);

  w.write("/scenario/gn_position_m", flatten(r.gn_world_m),
          fixed({k, 3}, "m", "ground nodes, world frame"));
  const std::vector<double> bs{r.bs_world_m.x(), r.bs_world_m.y(), r.bs_world_m.z()};
  w.write("/scenario/bs_position_m", bs, fixed({3}, "m", "base station, world frame"));
  w.attr("/scenario", "area_side_m", r.area_side_m);
  w.attr("/scenario", "altitude_m", r.altitude_m);
  w.attr("/scenario", "payload", r.payload);
  w.attr("/scenario", "payload_size", static_cast<std::int64_t>(r.payload_size));

  w.write("/plan/position_m", flatten(plan.position_m), fixed({n, 3}, "m", "slot waypoints q[n]"));
  w.write("/plan/served_gn", plan.served_gn, fixed({n}, "1", "GN served in slot n, -1 = idle"));
  w.write("/plan/slot_power_w", plan.slot_power_w, fixed({n}, "W", "P_d[n], eq. (14)"));
  w.write("/plan/slot_rate_bps", plan.slot_rate_bps, fixed({n}, "bit/s", "served GN's rate"));
  w.write("/plan/slot_speed_mps", plan.slot_speed_mps, fixed({n}, "m/s", "v[n]"));
  w.write("/plan/slot_relay_power_w", plan.slot_relay_power_w,
          fixed({n}, "W", "FDR P_u[n], Remark 1"));
  std::vector<double> snr_db(plan.slot_snr.size());
  for (std::size_t i = 0; i < snr_db.size(); ++i) {
    snr_db[i] = plan.served_gn[i] >= 0 ? linear_to_db(plan.slot_snr[i]) : std::nan("");
  }
  w.write("/plan/slot_snr_db", snr_db, fixed({n}, "dB", "served GN's SNR, NaN = idle"));
  w.write("/plan/gn_bits", to_vector(plan.gn_bits), fixed({k}, "bit", "planned bits per GN"));
  if (!plan.n_sweep_slots.empty()) {
    const auto m = static_cast<std::uint64_t>(plan.n_sweep_slots.size());
    std::vector<std::int32_t> slots(plan.n_sweep_slots.begin(), plan.n_sweep_slots.end());
    w.write("/plan/n_sweep_slots", slots, fixed({m}, "1", "candidate N"));
    w.write("/plan/n_sweep_r_min_bits", plan.n_sweep_r_min_bits,
            fixed({m}, "bit", "best r_min at N"));
  }
  if (!plan.iterations_r_min_bits.empty()) {
    w.write("/plan/iterations_r_min_bits", plan.iterations_r_min_bits,
            fixed({plan.iterations_r_min_bits.size()}, "bit", "r_min after each outer iteration"));
  }
  w.attr("/plan", "slots", static_cast<std::int64_t>(n));
  w.attr("/plan", "slot_s", plan.slot_s);
  w.attr("/plan", "r_min_bits", ps.r_min_bits);
  w.attr("/plan", "energy_j", ps.energy_j);
  w.attr("/plan", "algorithm", ps.algorithm);
  w.attr("/plan", "schedule", ps.schedule);
  w.attr("/plan", "schedule_status", ps.schedule_status);
  w.attr("/plan", "schedule_bound_bits", ps.schedule_bound_bits);
  w.attr("/plan", "schedule_gap", ps.schedule_gap);
  w.attr("/plan", "termination", ps.termination);
  w.attr("/plan", "iterations", static_cast<std::int64_t>(ps.iterations));
  w.attr("/plan", "min_slots", static_cast<std::int64_t>(ps.min_slots));
  w.attr("/plan", "max_slots", static_cast<std::int64_t>(ps.max_slots));
  w.attr("/plan", "wall_time_s", ps.wall_time_s);

  const Trace& tr = r.trace;
  w.write("/sim/time_s", tr.time_s, series(t, 0, "s"));
  w.write("/sim/position_m", flatten(tr.position_m),
          series(t, 3, "m", "flown position, world frame"));
  w.write("/sim/velocity_mps", flatten(tr.velocity_mps), series(t, 3, "m/s", "world frame"));
  w.write("/sim/reference_position_m", flatten(tr.reference_position_m),
          series(t, 3, "m", "position the flight was commanded to"));
  w.write("/sim/power_w", tr.power_w, series(t, 0, "W", "electrical power drawn"));
  w.write("/sim/energy_j", tr.energy_j, series(t, 0, "J", "energy drawn since take-off"));
  if (r.rigid_body) {
    w.write("/sim/attitude_wxyz", flatten(tr.attitude_wxyz), series(t, 4, "1", "q_world_body"));
    w.write("/sim/body_rate_radps", flatten(tr.body_rate_radps),
            series(t, 3, "rad/s", "body frame"));
    w.write("/sim/motor_thrust_n", flatten(tr.motor_thrust_n), series(t, 4, "N"));
    w.write("/sim/motor_power_w", flatten(tr.motor_power_w), series(t, 4, "W"));
    if (r.power_source == "bemt") {
      w.write("/sim/rotor_speed_radps", flatten(tr.rotor_speed_radps),
              series(t, 4, "rad/s", "rotor speeds (BEMT rotors, motor state)"));
      w.write("/sim/shaft_power_w", tr.shaft_power_w,
              series(t, 0, "W", "sum of the rotors' aerodynamic shaft powers"));
      w.write("/sim/battery_voltage_v", tr.battery_voltage_v,
              series(t, 0, "V", "battery pack terminal voltage"));
      w.write("/sim/battery_current_a", tr.battery_current_a,
              series(t, 0, "A", "battery pack current"));
      w.write("/sim/state_of_charge", tr.state_of_charge,
              series(t, 0, "1", "battery state of charge"));
    }
  }
  w.attr("/sim", "outcome", std::string(physics::to_string(r.outcome)));
  w.attr("/sim", "outcome_time_s", r.outcome_time_s);
  w.attr("/sim", "crash_cause", std::string(physics::to_string(r.crash_cause)));
  w.attr("/sim", "power_source", r.power_source);
  w.attr("/sim", "vehicle", r.vehicle);
  w.attr("/sim", "takeoff_landing_energy_j", r.takeoff_landing_energy_j);
  w.attr("/sim", "engine", r.engine);
  w.attr("/sim", "steps", static_cast<std::int64_t>(r.steps));
  w.attr("/sim", "flight_time_s", r.flight_time_s);
  w.attr("/sim", "energy_j", r.flown_energy_j);
  w.attr("/sim", "battery_j", r.battery_j);
  if (r.battery_depleted_at_s >= 0)
    w.attr("/sim", "battery_depleted_at_s", r.battery_depleted_at_s);

  // Physics-vs-model energy, slot by slot: what the flight drew against eq. (14) x delta_t.
  std::vector<double> model_j(plan.slot_power_w.size());
  for (std::size_t i = 0; i < model_j.size(); ++i) model_j[i] = plan.slot_power_w[i] * plan.slot_s;
  w.write("/validation/slot_energy_sim_j", r.slot_energy_flown_j,
          fixed({r.slot_energy_flown_j.size()}, "J", "energy drawn while flying slot n"));
  w.write("/validation/slot_energy_model_j", model_j,
          fixed({n}, "J", "planned P_d[n] delta_t of the analytic model"));
  w.attr("/validation", "energy_sim_j", r.flown_energy_j);
  w.attr("/validation", "energy_model_j", ps.energy_j);
  w.attr("/validation", "rel_error",
         ps.energy_j > 0 ? (r.flown_energy_j - ps.energy_j) / ps.energy_j : 0.0);
  w.attr("/validation", "power_model", r.power_model);

  std::vector<std::int32_t> served(tr.served_gn.begin(), tr.served_gn.end());
  w.write("/radio/served_gn", served, series(t, 0, "1", "-1 = idle"));
  w.write("/radio/snr_db", tr.snr_db, series(t, 0, "dB", "served GN's SNR, NaN = idle"));
  w.write("/radio/rate_bps", tr.rate_bps, series(t, 0, "bit/s"));
  w.write("/radio/relay_power_w", tr.relay_power_w, series(t, 0, "W", "FDR P_u at true distances"));
  w.write("/radio/gn_bits", to_vector(r.flown_gn_bits),
          fixed({k}, "bit", "bits delivered in the flight, integrated every step"));
  w.attr("/radio", "r_min_bits", r.flown_r_min_bits);
  if (r.radio_v2) {
    const bool ris = r.payload == "ris";
    w.write("/radio/theta_in_rad", tr.theta_in_rad,
            series(t, 0, "rad",
                   ris ? "incidence angle: GN from the panel normal, panel frame, NaN = idle"
                       : "GN from the antenna boresight, NaN = idle"));
    w.write("/radio/theta_out_rad", tr.theta_out_rad,
            series(t, 0, "rad",
                   ris ? "reflection angle: BS from the panel normal, panel frame, NaN = idle"
                       : "BS from the antenna boresight, NaN = idle"));
    w.write("/radio/gain_in", tr.gain_in,
            series(t, 0, "1", ris ? "element pattern cos^q(theta_in)" : "antenna gain towards GN"));
    w.write("/radio/gain_out", tr.gain_out,
            series(t, 0, "1", ris ? "element pattern cos^q(theta_out)" : "antenna gain towards BS"));
    w.write("/radio/array_factor", tr.array_factor,
            series(t, 0, "1", "RIS |AF|^2 / M^2 of the phases aligned for the slot (1 = aligned)"));
    w.write("/radio/hop1_gain", tr.hop1_gain, series(t, 0, "1", "GN -> UAV channel power gain"));
    w.write("/radio/hop2_gain", tr.hop2_gain, series(t, 0, "1", "UAV -> BS channel power gain"));
    std::vector<double> planned_db(n), flown_db(n);
    for (std::size_t i = 0; i < n; ++i) {
      const bool idle = plan.served_gn[i] < 0;
      planned_db[i] = idle ? std::nan("") : linear_to_db(plan.slot_snr[i]);
      flown_db[i] = idle ? std::nan("") : linear_to_db(r.slot_snr_flown[i]);
    }
    w.write("/radio/slot_snr_planned_db", planned_db,
            fixed({n}, "dB", "served GN's SNR the plan priced, NaN = idle"));
    w.write("/radio/slot_snr_flown_db", flown_db,
            fixed({n}, "dB", "served GN's SNR averaged (linear) over the slot's flown steps"));
    w.write("/radio/slot_bits_planned", [&] {
      std::vector<double> b(n);
      for (std::size_t i = 0; i < n; ++i) b[i] = plan.slot_rate_bps[i] * plan.slot_s;
      return b;
    }(), fixed({n}, "bit", "bits the plan expects in slot n"));
    w.write("/radio/slot_bits_flown", r.slot_bits_flown,
            fixed({n}, "bit", "bits delivered while flying slot n"));
    w.attr("/radio", "attitude_aware", static_cast<std::int64_t>(r.attitude_aware ? 1 : 0));
    w.attr("/radio", "channel", r.channel);
    w.attr("/radio", "phase_tracking", r.phase_tracking);
    w.attr("/radio", "channel_seed", static_cast<std::int64_t>(r.channel_seed));
  }
  w.commit();
}

std::string describe_log(const std::filesystem::path& file) {
  const H5Reader rd(file);
  std::ostringstream o;
  o << file.string() << "\n";
  if (rd.has_attr("/", "skyrelay_version") && rd.has_attr("/plan", "r_min_bits")) {
    o << std::fixed << std::setprecision(3);
    o << "  skyrelay " << rd.attr_string("/", "skyrelay_version") << ", seed "
      << rd.attr_int("/", "seed") << ", payload " << rd.attr_string("/", "payload") << ", engine "
      << rd.attr_string("/", "engine") << "\n";
    o << "  plan   " << rd.attr_string("/plan", "algorithm") << " / "
      << rd.attr_string("/plan", "schedule") << " schedule, N = " << rd.attr_int("/plan", "slots")
      << " slots of " << rd.attr_double("/plan", "slot_s") << " s\n";
    o << "  r_min  planned " << rd.attr_double("/plan", "r_min_bits") / 1e6 << " Mbit, flown "
      << rd.attr_double("/radio", "r_min_bits") / 1e6 << " Mbit\n";
    o << std::setprecision(1);
    o << "  energy planned " << rd.attr_double("/plan", "energy_j") / 1e3 << " kJ, flown "
      << rd.attr_double("/sim", "energy_j") / 1e3 << " kJ of "
      << rd.attr_double("/sim", "battery_j") / 1e3 << " kJ; flight "
      << rd.attr_double("/sim", "flight_time_s") << " s\n";
  }
  // Walk the tree depth first in name order: datasets with shape and units.
  std::function<void(const std::string&)> walk = [&](const std::string& group) {
    for (const std::string& name : rd.list(group)) {
      const std::string path = (group == "/" ? "/" : group + "/") + name;
      if (rd.is_group(path)) {
        walk(path);
        continue;
      }
      o << "  " << std::left << std::setw(34) << path << " (";
      const auto d = rd.dims(path);
      for (std::size_t i = 0; i < d.size(); ++i) o << (i ? ", " : "") << d[i];
      o << ")";
      if (rd.has_attr(path, "units")) o << " [" << rd.attr_string(path, "units") << "]";
      o << "\n";
    }
  };
  walk("/");
  return o.str();
}

}  // namespace skyrelay::cosim
