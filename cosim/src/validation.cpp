#include "skyrelay/cosim/validation.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "flatten.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/physics/reference.hpp"
#include "skyrelay/physics/vehicle_file.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/planner/power.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "skyrelay/scenarios/physics_model.hpp"

namespace skyrelay::cosim {
namespace {

// Arc-length parameterised polyline.
struct Polyline {
  std::vector<Eigen::Vector3d> p;
  std::vector<double> s;  // cumulative length at each vertex

  explicit Polyline(std::vector<Eigen::Vector3d> points) : p(std::move(points)) {
    s.assign(p.size(), 0.0);
    for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  }
  double length() const { return s.back(); }
  Eigen::Vector3d at(double arc) const {
    const auto it = std::upper_bound(s.begin(), s.end(), arc);
    if (it == s.begin()) return p.front();
    if (it == s.end()) return p.back();
    const std::size_t i = static_cast<std::size_t>(it - s.begin());
    const double len = s[i] - s[i - 1];
    const double f = len > 0 ? (arc - s[i - 1]) / len : 0.0;
    return p[i - 1] + f * (p[i] - p[i - 1]);
  }
};

std::vector<Eigen::Vector2d> circle_path(double radius_m) {
  // The paper's circle benchmark (Fig. 2): BS -> (r, 0), counter-clockwise circle, back.
  std::vector<Eigen::Vector2d> pts{{0.0, 0.0}};
  const int arc_points = 360;
  for (int i = 0; i <= arc_points; ++i) {
    const double a = 2.0 * kPi * i / arc_points;
    pts.emplace_back(radius_m * std::cos(a), radius_m * std::sin(a));
  }
  pts.emplace_back(0.0, 0.0);
  return pts;
}

scenarios::Scenario with(const scenarios::Scenario& base, const std::vector<std::string>& sets) {
  // Re-resolve through the loader so every override is validated like a user's.
  return scenarios::load_scenario(scenarios::to_yaml(base), "validation", sets);
}

std::string number(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// Slot points from rest at the start to rest at the end of the polyline (not closed).
std::vector<Eigen::Vector3d> march(const std::vector<Eigen::Vector3d>& polyline,
                                   const std::vector<std::size_t>& stops, double speed_mps,
                                   double accel_mps2, double slot_s) {
  const Polyline path(polyline);
  std::vector<double> stop_s;
  for (std::size_t i : stops) stop_s.push_back(path.s.at(i));
  stop_s.push_back(path.length());
  std::sort(stop_s.begin(), stop_s.end());

  // March a point along the path at 1 ms: accelerate at accel_mps2 to speed_mps, and brake so
  // that it comes to rest exactly at the next stop (v <= sqrt(2 a d)).
  const double dt = 1e-3;
  const auto per_slot = static_cast<long>(std::llround(slot_s / dt));
  std::vector<Eigen::Vector3d> q;
  double arc = 0.0, v = 0.0;
  std::size_t next = 0;
  while (next < stop_s.size() && stop_s[next] <= 0.0) ++next;
  long step = 0;
  auto emit = [&] { q.push_back(path.at(arc)); };
  emit();  // q[0]: the start, where the first (take-off) slot is spent
  while (next < stop_s.size()) {
    const double remaining = stop_s[next] - arc;
    v = std::min({speed_mps, v + accel_mps2 * dt, std::sqrt(2.0 * accel_mps2 * remaining)});
    arc += v * dt;
    if (stop_s[next] - arc < 1e-6 || (v < 1e-9 && remaining < 1e-3)) {
      arc = stop_s[next];
      v = 0.0;
      ++next;
    }
    if (++step % per_slot == 0) emit();
  }
  if (step % per_slot != 0) emit();  // rest at the end point for the rest of the slot
  return q;
}

// The vehicle's Zeng parameters (stated by its file or derived from its rotor) at s's mass.
planner::ZengParams vehicle_zeng_params(const scenarios::Scenario& s) {
  return physics::zeng_parameters(scenarios::vehicle_file(s),
                                  s.uav.mass_kg + scenarios::payload_weight_kg(s),
                                  s.environment.gravity_mps2, s.environment.air_density_kgpm3);
}

Manoeuvre manoeuvre(std::string name, std::string description, scenarios::Scenario s,
                    std::vector<Eigen::Vector3d> q) {
  Manoeuvre m;
  m.name = std::move(name);
  m.description = std::move(description);
  m.scenario = std::move(s);
  m.q_world_m = std::move(q);
  return m;
}

}  // namespace

std::vector<Eigen::Vector3d> waypoints_along(const std::vector<Eigen::Vector3d>& polyline,
                                             const std::vector<std::size_t>& stops,
                                             double speed_mps, double accel_mps2, double slot_s) {
  std::vector<Eigen::Vector3d> q = march(polyline, stops, speed_mps, accel_mps2, slot_s);
  q.push_back(q.front());  // one slot at rest at the end point, then q[N-1] == q[0]
  q.back() = q.front();
  return q;
}

std::vector<Eigen::Vector3d> waypoints_along(const std::vector<Eigen::Vector2d>& polyline,
                                             const std::vector<std::size_t>& stops,
                                             double speed_mps, double accel_mps2, double altitude_m,
                                             double slot_s) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(polyline.size());
  for (const Eigen::Vector2d& xy : polyline) p.emplace_back(xy.x(), xy.y(), altitude_m);
  return waypoints_along(p, stops, speed_mps, accel_mps2, slot_s);
}

std::vector<Manoeuvre> canonical_manoeuvres(const scenarios::Scenario& base) {
  // uav.vehicle=auto: each payload flies the paper's vehicle for it (mn505s, at4130); a
  // --set uav.vehicle only selects the speed sweep.
  const scenarios::Scenario fdr = with(base, {"physics.engine=bullet", "uav.vehicle=auto",
                                              "payload.type=fdr", "payload.antennas=12"});
  const scenarios::Scenario ris = with(base, {"physics.engine=bullet", "uav.vehicle=auto",
                                              "payload.type=ris", "payload.elements=1000"});
  const double h = fdr.uav.altitude_m;
  const double dt = fdr.planner.slot_s;
  const Eigen::Vector3d above_bs(fdr.base_station.position_m.x(), fdr.base_station.position_m.y(),
                                 h);
  auto hover = [&](double seconds) {
    return std::vector<Eigen::Vector3d>(static_cast<std::size_t>(seconds / dt), above_bs);
  };
  std::vector<Manoeuvre> set;
  set.push_back(manoeuvre("hover_ris_m1000", "60 s hover above the BS, RIS M = 1000 (MN505-s)", ris,
                          hover(60.0)));
  set.push_back(manoeuvre("hover_fdr_an12", "60 s hover above the BS, FDR A_n = 12 (AT4130)", fdr,
                          hover(60.0)));
  for (int m : {400, 1600}) {
    set.push_back(manoeuvre("hover_ris_m" + std::to_string(m),
                            "30 s hover above the BS, RIS M = " + std::to_string(m) + " (MN505-s)",
                            with(ris, {"payload.elements=" + std::to_string(m)}), hover(30.0)));
  }
  // Hovering against the wind: the same physics as flying at that airspeed (plus turbulence).
  for (double w : {0.0, 5.0, 10.0, 15.0}) {
    const std::string v = number(w);
    set.push_back(manoeuvre("hover_wind_" + v + "mps",
                            "30 s hover, FDR A_n = 12, mean wind " + v + " m/s",
                            with(fdr, {"environment.wind_speed_mps=" + v}), hover(30.0)));
  }
  set.push_back(manoeuvre(
      "hover_wind_15mps_turb", "30 s hover, FDR A_n = 12, mean wind 15 m/s + Dryden",
      with(fdr, {"environment.wind_speed_mps=15", "environment.turbulence=true"}), hover(30.0)));
  for (double v : {5.0, 10.0, 15.0}) {
    // Out and back along x: ramps at 1.5 m/s^2, 30 s of cruise each way, a stop at the far end.
    const double d = v * 30.0 + v * v / 1.5;
    std::ostringstream name, desc;
    name << "cruise_" << v << "mps";
    desc << "straight line out and back at " << v << " m/s (" << d << " m each way)";
    Manoeuvre m = manoeuvre(name.str(), desc.str(), fdr,
                            waypoints_along({{0, 0}, {d, 0}, {0, 0}}, {1}, v, 1.5, h, dt));
    m.cruise_speed_mps = v;
    set.push_back(std::move(m));
  }
  {
    const std::vector<Eigen::Vector2d> path = circle_path(150.0);
    set.push_back(manoeuvre("circle",
                            "paper's circle benchmark, r = 150 m at 10 m/s, stops at the joints",
                            fdr, waypoints_along(path, {1, path.size() - 2}, 10.0, 1.5, h, dt)));
  }
  // Hard accelerations: the reference may use what the vehicle can give, so the plan is flown
  // as timed rather than stretched.
  const scenarios::Scenario agile = with(fdr, {"physics.max_reference_accel_mps2=12"});
  set.push_back(manoeuvre("square_stops",
                          "100 m square at 15 m/s, stopping at every corner (4 m/s^2)", agile,
                          waypoints_along({{0, 0}, {100, 0}, {100, 100}, {0, 100}, {0, 0}},
                                          {1, 2, 3}, 15.0, 4.0, h, dt)));
  {
    // 5 s hold, climb 50 m at 2 m/s (1 m/s^2 ramps), 10 s hold, descend, 5 s hold. The climb
    // window runs from the 3rd slot of the first hold to the 7th of the top hold, where the
    // spline has settled at rest (its end conditions ring for a slot or two).
    const double dh = 50.0;
    const Eigen::Vector3d top = above_bs + Eigen::Vector3d(0.0, 0.0, dh);
    std::vector<Eigen::Vector3d> q(5, above_bs);
    const std::vector<Eigen::Vector3d> up = march({above_bs, top}, {}, 2.0, 1.0, dt);
    q.insert(q.end(), up.begin() + 1, up.end());
    const std::size_t top_begin = q.size();
    q.insert(q.end(), 10, top);
    const std::vector<Eigen::Vector3d> down = march({top, above_bs}, {}, 2.0, 1.0, dt);
    q.insert(q.end(), down.begin() + 1, down.end());
    q.insert(q.end(), 5, above_bs);
    Manoeuvre m =
        manoeuvre("climb_descent", "FDR A_n = 12: 100 m -> 150 m at 2 m/s, 10 s hold, back down",
                  fdr, std::move(q));
    m.climb_height_m = dh;
    m.climb_begin_slot = 2;
    m.climb_end_slot = top_begin + 7;
    set.push_back(std::move(m));
  }
  return set;
}

ManoeuvreResult fly_manoeuvre(const Manoeuvre& m) {
  const planner::Problem problem = scenarios::planner_problem(m.scenario);
  planner::Plan plan;
  plan.slot_s = m.scenario.planner.slot_s;
  plan.position_m = m.q_world_m;
  plan.served_gn.assign(plan.position_m.size(), -1);  // energy only: the radio is idle
  planner::evaluate_plan(problem, plan);              // paper model, eq. (14)

  ManoeuvreResult r;
  r.name = m.name;
  r.description = m.description;
  r.slots = static_cast<int>(plan.position_m.size());
  r.planned_s = r.slots * plan.slot_s;
  r.wind_mps = m.scenario.environment.wind_speed_mps;
  r.turbulence = m.scenario.environment.turbulence;
  r.mass_kg = scenarios::vehicle_model(m.scenario).mass_kg();
  const planner::PowerParams& pw = problem.power;
  const double fixed_w = pw.payload_fixed_power_w + pw.navigation_power_w;
  const std::vector<double> kin =
      planner::slot_thrust_powers_w(pw, planner::PowerModelKind::kinematic, plan.position_m);
  planner::PowerParams zeng_pw = pw;
  zeng_pw.zeng = vehicle_zeng_params(m.scenario);
  const std::vector<double> zeng =
      planner::slot_thrust_powers_w(zeng_pw, planner::PowerModelKind::zeng, plan.position_m);
  for (std::size_t n = 0; n < kin.size(); ++n) {
    r.slot_energy_paper_j.push_back(plan.slot_power_w[n] * plan.slot_s);
    r.slot_energy_kinematic_j.push_back((kin[n] + fixed_w) * plan.slot_s);
    r.slot_energy_zeng_j.push_back((zeng[n] + fixed_w) * plan.slot_s);
  }
  // Zeng's P(V) is level flight in still air: not for vertical manoeuvres or strong winds
  // (above the paper's v_a = 2.5 m/s, which every other manoeuvre flies in).
  r.zeng_applies = m.climb_height_m == 0.0 && r.wind_mps <= 2.5;
  const std::vector<double> speed = plan.slot_speed_mps;

  // A manoeuvre is a flight, not a mission: its climbs leave the flight altitude and its
  // energy is not budgeted.
  const RunRecord run = fly_plan(m.scenario, std::move(plan), {}, {}, PlanCheck::skip);
  r.power_source = run.power_source;
  r.vehicle = run.vehicle.empty() ? m.scenario.uav.motor.name : run.vehicle;
  r.flown_s = run.flight_time_s;
  r.energy_physics_j = run.flown_energy_j;
  r.slot_energy_physics_j = run.slot_energy_flown_j;
  r.battery_depleted = run.battery_depleted_at_s >= 0.0;
  r.outcome = run.outcome;
  r.crash_cause = run.crash_cause;
  for (double e : r.slot_energy_paper_j) r.energy_paper_j += e;
  for (double e : r.slot_energy_kinematic_j) r.energy_kinematic_j += e;
  for (double e : r.slot_energy_zeng_j) r.energy_zeng_j += e;
  r.rel_error_paper = (r.energy_paper_j - r.energy_physics_j) / r.energy_physics_j;
  r.rel_error_kinematic = (r.energy_kinematic_j - r.energy_physics_j) / r.energy_physics_j;
  r.rel_error_zeng = (r.energy_zeng_j - r.energy_physics_j) / r.energy_physics_j;
  double sq = 0.0;
  for (std::size_t i = 0; i < run.trace.time_s.size(); ++i) {
    sq += (run.trace.position_m[i] - run.trace.reference_position_m[i]).squaredNorm();
  }
  r.tracking_rms_m = run.trace.time_s.empty() ? 0.0 : std::sqrt(sq / run.trace.time_s.size());
  r.time_s = run.trace.time_s;
  r.position_m = run.trace.position_m;
  r.reference_position_m = run.trace.reference_position_m;
  r.shaft_power_w = run.trace.shaft_power_w;
  if (!r.shaft_power_w.empty()) {
    for (double p : r.shaft_power_w) r.mean_shaft_power_w += p;
    r.mean_shaft_power_w /= static_cast<double>(r.shaft_power_w.size());
  }
  if (m.cruise_speed_mps > 0.0) {
    // Slots in steady cruise: this one and both neighbours at the cruise speed (a[n] = 0).
    const std::size_t n_count = speed.size();
    for (std::size_t n = 1; n + 1 < n_count; ++n) {
      const double tol = 1e-6 * m.cruise_speed_mps;
      if (std::abs(speed[n - 1] - m.cruise_speed_mps) < tol &&
          std::abs(speed[n] - m.cruise_speed_mps) < tol &&
          std::abs(speed[n + 1] - m.cruise_speed_mps) < tol) {
        ++r.cruise_slots;
        r.cruise_energy_physics_j += r.slot_energy_physics_j[n];
        r.cruise_energy_paper_j += r.slot_energy_paper_j[n];
      }
    }
  }
  if (m.climb_height_m > 0.0) {
    r.climb_height_m = m.climb_height_m;
    const std::size_t end = std::min(m.climb_end_slot, r.slot_energy_physics_j.size());
    for (std::size_t n = m.climb_begin_slot; n < end; ++n) {
      r.climb_energy_physics_j += r.slot_energy_physics_j[n];
    }
    r.climb_window_s = static_cast<double>(end - std::min(end, m.climb_begin_slot)) * pw.slot_s;
    const double t0 = static_cast<double>(m.climb_begin_slot) * pw.slot_s;
    const double t1 = t0 + r.climb_window_s;
    for (std::size_t i = 0; i + 1 < r.time_s.size() && i < r.shaft_power_w.size(); ++i) {
      if (r.time_s[i] >= t0 && r.time_s[i] < t1) {
        r.climb_shaft_energy_j += r.shaft_power_w[i] * (r.time_s[i + 1] - r.time_s[i]);
      }
    }
  }
  return r;
}

std::vector<ManoeuvreResult> validate(const std::vector<Manoeuvre>& set) {
  std::vector<ManoeuvreResult> out;
  out.reserve(set.size());
  for (const Manoeuvre& m : set) out.push_back(fly_manoeuvre(m));
  return out;
}

scenarios::Scenario sweep_scenario(const scenarios::Scenario& base, const std::string& vehicle) {
  const physics::VehicleFile f = physics::load_vehicle_by_name(vehicle);
  std::vector<std::string> sets{"physics.engine=bullet", "uav.vehicle=" + vehicle,
                                "uav.mass_kg=" + number(f.mass_kg), "environment.turbulence=false"};
  if (vehicle == "zeng2019") {
    // Zeng's W = 20 N is the whole aircraft: the smallest payload the schema allows, weightless.
    sets.insert(sets.end(),
                {"payload.type=fdr", "payload.antennas=2", "payload.antenna_weight_kg=0"});
  } else if (vehicle == "mn505s") {
    sets.insert(sets.end(), {"payload.type=ris", "payload.elements=1000"});
  } else if (vehicle == "at4130") {
    sets.insert(sets.end(), {"payload.type=fdr", "payload.antennas=12"});
  }
  return with(base, sets);
}

std::vector<std::string> sweep_vehicles(const scenarios::Scenario& base) {
  if (base.uav.vehicle != "auto") return {base.uav.vehicle};
  return physics::available_vehicle_names();
}

SpeedSweep speed_sweep(const scenarios::Scenario& s, const SpeedSweepOptions& opt) {
  std::vector<double> speeds = opt.speeds_mps;
  if (speeds.empty()) {
    for (int v = 0; v <= 20; ++v) speeds.push_back(v);
  }
  physics::VehicleModel vm = scenarios::vehicle_model(s);
  const bool bemt = vm.power == physics::PowerSource::bemt;
  if (bemt) {
    vm.rotorcraft.drag_area_body_m2 *= opt.drag_area_scale;
  } else {
    vm.drag_coefficient *= opt.drag_area_scale;
  }
  const physics::ControllerGains gains = scenarios::controller_gains(s, vm);
  const planner::PowerParams pw = scenarios::power_params(s);
  planner::PowerParams still = pw;  // the sweep is V through still air
  still.wind_speed_mps = 0.0;
  const planner::ZengParams zeng = vehicle_zeng_params(s);

  SpeedSweep out;
  out.vehicle = bemt ? scenarios::vehicle_name(s) : s.uav.motor.name;
  out.power_source = bemt ? "bemt" : "table_fit";
  out.payload = s.payload.type == scenarios::PayloadType::ris
                    ? "ris M = " + std::to_string(s.payload.elements)
                    : "fdr A_n = " + std::to_string(s.payload.antennas);
  out.mass_kg = vm.mass_kg();
  out.air_density_kgpm3 = vm.air_density_kgpm3;
  out.gravity_mps2 = vm.gravity_mps2;
  const double radius_m = bemt ? vm.rotorcraft.rotor.blade.radius_m : vm.rotor_radius_m;
  out.rotor_disc_area_m2 = kPi * radius_m * radius_m;
  const double ideal_scale = 1.0 / std::sqrt(2.0 * vm.air_density_kgpm3 * out.rotor_disc_area_m2);

  const Eigen::Vector3d hold(s.base_station.position_m.x(), s.base_station.position_m.y(),
                             s.uav.altitude_m);
  const double dt = vm.physics_step_s;
  const auto steps = static_cast<long>(std::llround(opt.hold_s / dt));
  const long average_from = steps - static_cast<long>(std::llround(opt.average_s / dt));
  for (double v : speeds) {
    physics::WindModel wind = scenarios::wind_model(s);
    wind.mean_speed_mps = v;
    wind.turbulence = false;
    physics::Simulator sim(vm, gains, wind, physics::Reference::hover(hold, opt.hold_s), s.seed);
    double motors = 0.0, shaft = 0.0, ideal = 0.0, tilt = 0.0, omega = 0.0;
    long samples = 0;
    for (long k = 0; k < steps; ++k) {
      sim.step();
      const physics::VehicleState& st = sim.state();
      if (st.outcome != physics::FlightOutcome::flying) break;
      if (k < average_from) continue;
      for (int i = 0; i < 4; ++i) {
        motors += st.motor_power_w[i];
        ideal += std::pow(std::max(0.0, st.motor_thrust_n[i]), 1.5) * ideal_scale;
        omega += 0.25 * st.rotor_speed_radps[i];
      }
      shaft += st.shaft_power_w;
      tilt += std::acos(std::clamp(st.q_world_body.toRotationMatrix()(2, 2), -1.0, 1.0));
      ++samples;
    }
    const double n =
        samples > 0 ? static_cast<double>(samples) : std::numeric_limits<double>::quiet_NaN();
    out.speed_mps.push_back(v);
    out.power_physics_w.push_back(motors / n);
    out.shaft_power_physics_w.push_back(shaft / n);
    out.momentum_ideal_power_w.push_back(ideal / n);
    out.pitch_deg.push_back(tilt / n * 180.0 / kPi);
    out.rotor_speed_radps.push_back(omega / n);
    out.crashed.push_back(sim.state().outcome == physics::FlightOutcome::crashed ? 1 : 0);
    std::string outcome = physics::to_string(sim.state().outcome);
    if (sim.state().outcome == physics::FlightOutcome::crashed) {
      outcome += std::string(" (") + physics::to_string(sim.state().crash_cause) + " at " +
                 number(sim.state().outcome_time_s) + " s)";
    }
    out.outcome.push_back(outcome);
    out.power_paper_w.push_back(planner::thrust_power_w(still, v));
    planner::PowerParams windy = pw;
    windy.wind_speed_mps = v;
    out.power_paper_hover_wind_w.push_back(planner::thrust_power_w(windy, 0.0));
    out.power_zeng_w.push_back(planner::zeng_power_w(zeng, v));
    out.power_kinematic_w.push_back(still.motor.power_w(planner::kinematic_weight_kg(
        still, Eigen::Vector3d::Zero(), Eigen::Vector3d(v, 0.0, 0.0))));
  }
  return out;
}

StaticPowerComparison static_power_comparison(const scenarios::Scenario& s,
                                              const std::vector<double>& weight_kg) {
  const scenarios::Scenario b = with(s, {"physics.power=bemt"});
  const physics::VehicleModel vm = scenarios::vehicle_model(b);
  const physics::BatteryModel& bat = vm.rotorcraft.battery;
  const double v_bus = bat.cells_series * bat.ocv_per_cell_v(0.5);
  StaticPowerComparison c;
  c.vehicle = scenarios::vehicle_name(b);
  c.motor_fit = b.uav.motor.name;
  for (double w : weight_kg) {
    const physics::RotorOperatingPoint op = physics::static_operating_point(
        vm.rotorcraft, 0.25 * w * vm.gravity_mps2, vm.air_density_kgpm3, v_bus);
    c.weight_kg.push_back(w);
    c.power_physics_w.push_back(4.0 * op.electrical_power_w);
    c.power_fit_w.push_back(b.uav.motor.power_w(w));
    c.saturated.push_back(op.duty > 1.0 ? 1 : 0);
  }
  return c;
}

std::string validation_table(const std::vector<ManoeuvreResult>& results) {
  std::ostringstream o;
  o << std::fixed;
  o << std::left << std::setw(22) << "manoeuvre" << std::setw(9) << "vehicle" << std::right
    << std::setw(7) << "plan s" << std::setw(8) << "flown s" << std::setw(11) << "physics kJ"
    << std::setw(10) << "paper kJ" << std::setw(8) << "err %" << std::setw(9) << "kin. kJ"
    << std::setw(8) << "err %" << std::setw(9) << "zeng kJ" << std::setw(8) << "err %"
    << std::setw(10) << "track RMS" << std::setw(22) << "cruise paper/physics"
    << "\n";
  for (const ManoeuvreResult& r : results) {
    o << std::left << std::setw(22) << r.name << std::setw(9) << r.vehicle << std::right
      << std::setprecision(1) << std::setw(7) << r.planned_s << std::setw(8) << r.flown_s
      << std::setprecision(2) << std::setw(11) << r.energy_physics_j / 1e3 << std::setw(10)
      << r.energy_paper_j / 1e3 << std::setprecision(1) << std::setw(8) << 100.0 * r.rel_error_paper
      << std::setprecision(2) << std::setw(9) << r.energy_kinematic_j / 1e3 << std::setprecision(1)
      << std::setw(8) << 100.0 * r.rel_error_kinematic;
    if (r.zeng_applies) {
      o << std::setprecision(2) << std::setw(9) << r.energy_zeng_j / 1e3 << std::setprecision(1)
        << std::setw(8) << 100.0 * r.rel_error_zeng;
    } else {
      o << std::setw(9) << "-" << std::setw(8) << "-";
    }
    o << std::setprecision(3) << std::setw(8) << r.tracking_rms_m << " m";
    if (r.cruise_slots > 0) {
      o << std::setprecision(3) << std::setw(14)
        << r.cruise_energy_paper_j / r.cruise_energy_physics_j << " (" << r.cruise_slots
        << " slots)";
    }
    if (r.climb_height_m > 0.0) {
      o << std::setprecision(2) << "  climb window " << r.climb_energy_physics_j / 1e3 << " kJ / "
        << std::setprecision(0) << r.climb_window_s << " s";
    }
    if (r.outcome == physics::FlightOutcome::crashed) {
      o << "  CRASHED (" << physics::to_string(r.crash_cause) << ")";
    }
    if (r.battery_depleted) o << "  BATTERY DEPLETED";
    o << "\n";
  }
  const std::string source = results.empty() ? "" : results.front().power_source;
  o << "err % = (model - physics) / physics; physics.power = " << source
    << (source == "bemt" ? " (blade-element rotors, BLDC motors + ESC, LiPo)"
                         : " (the paper's Table I fit per motor)")
    << ". zeng: Zeng's P(V) at the slot's\naverage speed + payload power, shaft power (no motor "
       "or ESC losses); '-' where it does not apply (climb,\nwind above 2.5 m/s). Mean wind "
       "2.5 m/s unless the name says otherwise.\n";
  return o.str();
}

std::string speed_sweep_table(const SpeedSweep& w) {
  std::ostringstream o;
  o << std::fixed << w.vehicle << " (" << w.power_source << ", " << w.payload << ", "
    << std::setprecision(3) << w.mass_kg << " kg): steady level flight, held against a mean wind "
    << "of V\n";
  o << std::right << std::setw(6) << "V m/s" << std::setw(11) << "physics W" << std::setw(10)
    << "shaft W" << std::setw(10) << "paper W" << std::setw(13) << "paper(v_a) W" << std::setw(9)
    << "zeng W" << std::setw(12) << "kinematic W" << std::setw(10) << "ideal W" << std::setw(8)
    << "tilt" << std::setw(10) << "omega"
    << "\n";
  for (std::size_t i = 0; i < w.speed_mps.size(); ++i) {
    o << std::setprecision(0) << std::setw(6) << w.speed_mps[i] << std::setprecision(1)
      << std::setw(11) << w.power_physics_w[i] << std::setw(10) << w.shaft_power_physics_w[i]
      << std::setw(10) << w.power_paper_w[i] << std::setw(13) << w.power_paper_hover_wind_w[i]
      << std::setw(9) << w.power_zeng_w[i] << std::setw(12) << w.power_kinematic_w[i]
      << std::setw(10) << w.momentum_ideal_power_w[i] << std::setw(7) << w.pitch_deg[i] << "d"
      << std::setprecision(0) << std::setw(10) << w.rotor_speed_radps[i];
    if (w.outcome[i] != "flying") o << "  " << w.outcome[i];
    o << "\n";
  }
  const auto it = std::min_element(w.power_physics_w.begin(), w.power_physics_w.end());
  if (it != w.power_physics_w.end()) {
    const auto i = static_cast<std::size_t>(it - w.power_physics_w.begin());
    o << "minimum physics power " << std::setprecision(1) << *it << " W at " << std::setprecision(0)
      << w.speed_mps[i] << " m/s. physics: motors' electrical power; shaft: rotors' aerodynamic\n"
      << "power; paper: eq. (17) at speed V, v_a = 0; paper(v_a): eq. (17) hovering in a wind "
         "v_a = V;\nzeng: Zeng's P(V), this vehicle's parameters (shaft power); kinematic: motor "
         "fit at |m g - F_d(V)|;\nideal: sum of T^1.5 / sqrt(2 rho A) per rotor.\n";
  }
  return o.str();
}

std::string static_power_table(const StaticPowerComparison& c) {
  std::ostringstream o;
  o << std::fixed << c.vehicle << ": static thrust -> electrical power, bemt model vs the Table I "
    << "fit " << c.motor_fit << "\n";
  o << std::right << std::setw(10) << "weight kg" << std::setw(12) << "physics W" << std::setw(10)
    << "fit W" << std::setw(10) << "diff %"
    << "\n";
  for (std::size_t i = 0; i < c.weight_kg.size(); ++i) {
    o << std::setprecision(2) << std::setw(10) << c.weight_kg[i] << std::setprecision(1)
      << std::setw(12) << c.power_physics_w[i] << std::setw(10) << c.power_fit_w[i] << std::setw(10)
      << 100.0 * (c.power_physics_w[i] / c.power_fit_w[i] - 1.0)
      << (c.saturated[i] ? "  motor saturated" : "") << "\n";
  }
  return o.str();
}

void write_validation_log(const std::filesystem::path& file,
                          const std::vector<ManoeuvreResult>& results,
                          const std::vector<SpeedSweep>& sweeps,
                          const std::vector<StaticPowerComparison>& statics) {
  H5Writer w(file);
  for (const ManoeuvreResult& r : results) {
    const std::string g = "/" + r.name;
    const auto n = static_cast<std::uint64_t>(r.slot_energy_paper_j.size());
    const auto t = static_cast<std::uint64_t>(r.time_s.size());
    w.write(g + "/slot_energy_physics_j", r.slot_energy_physics_j,
            {{n}, "J", false, "drawn in slot n"});
    w.write(g + "/slot_energy_paper_j", r.slot_energy_paper_j,
            {{n}, "J", false, "eq. (14) x delta_t"});
    w.write(g + "/slot_energy_kinematic_j", r.slot_energy_kinematic_j,
            {{n}, "J", false, "kinematic thrust model x delta_t"});
    w.write(g + "/slot_energy_zeng_j", r.slot_energy_zeng_j,
            {{n}, "J", false, "(Zeng P(V) + payload + navigation power) x delta_t"});
    w.write(g + "/time_s", r.time_s, {{t}, "s", true, ""});
    w.write(g + "/position_m", detail::flatten(r.position_m),
            {{t, 3}, "m", true, "flown, world frame"});
    w.write(g + "/reference_position_m", detail::flatten(r.reference_position_m),
            {{t, 3}, "m", true, "smoothed reference"});
    if (!r.shaft_power_w.empty()) {
      w.write(g + "/shaft_power_w", r.shaft_power_w,
              {{static_cast<std::uint64_t>(r.shaft_power_w.size())},
               "W",
               true,
               "sum of the rotors' shaft power"});
    }
    w.attr(g, "description", r.description);
    w.attr(g, "power_source", r.power_source);
    w.attr(g, "vehicle", r.vehicle);
    w.attr(g, "outcome", std::string(physics::to_string(r.outcome)));
    w.attr(g, "mass_kg", r.mass_kg);
    w.attr(g, "wind_mps", r.wind_mps);
    w.attr(g, "turbulence", static_cast<std::int64_t>(r.turbulence ? 1 : 0));
    w.attr(g, "energy_physics_j", r.energy_physics_j);
    w.attr(g, "energy_paper_j", r.energy_paper_j);
    w.attr(g, "energy_kinematic_j", r.energy_kinematic_j);
    w.attr(g, "energy_zeng_j", r.energy_zeng_j);
    w.attr(g, "zeng_applies", static_cast<std::int64_t>(r.zeng_applies ? 1 : 0));
    w.attr(g, "rel_error_paper", r.rel_error_paper);
    w.attr(g, "rel_error_kinematic", r.rel_error_kinematic);
    w.attr(g, "rel_error_zeng", r.rel_error_zeng);
    w.attr(g, "tracking_rms_m", r.tracking_rms_m);
    w.attr(g, "planned_s", r.planned_s);
    w.attr(g, "flown_s", r.flown_s);
    w.attr(g, "cruise_slots", static_cast<std::int64_t>(r.cruise_slots));
    w.attr(g, "cruise_energy_physics_j", r.cruise_energy_physics_j);
    w.attr(g, "cruise_energy_paper_j", r.cruise_energy_paper_j);
    if (r.climb_height_m > 0.0) {
      w.attr(g, "climb_height_m", r.climb_height_m);
      w.attr(g, "climb_energy_physics_j", r.climb_energy_physics_j);
      w.attr(g, "climb_window_s", r.climb_window_s);
    }
  }
  for (const SpeedSweep& s : sweeps) {
    const std::string g = "/" + s.vehicle + "/speed_sweep";
    const std::vector<std::uint64_t> n{static_cast<std::uint64_t>(s.speed_mps.size())};
    w.write(g + "/speed_mps", s.speed_mps, {n, "m/s", false, "airspeed (held against wind V)"});
    w.write(g + "/power_physics_w", s.power_physics_w,
            {n, "W", false, "motors' electrical power, mean of the last seconds"});
    w.write(g + "/shaft_power_physics_w", s.shaft_power_physics_w,
            {n, "W", false, "rotors' shaft power (bemt)"});
    w.write(g + "/power_paper_w", s.power_paper_w,
            {n, "W", false, "eq. (17) at speed V with v_a = 0"});
    w.write(g + "/power_paper_hover_wind_w", s.power_paper_hover_wind_w,
            {n, "W", false, "eq. (17) at V = 0 with v_a = V"});
    w.write(g + "/power_zeng_w", s.power_zeng_w,
            {n, "W", false, "Zeng et al. eq. (12), the vehicle's parameters"});
    w.write(g + "/power_kinematic_w", s.power_kinematic_w,
            {n, "W", false, "motor fit at |m g - F_drag(V)| / g"});
    w.write(g + "/momentum_ideal_power_w", s.momentum_ideal_power_w,
            {n, "W", false, "sum of T_i^1.5 / sqrt(2 rho A)"});
    w.write(g + "/pitch_deg", s.pitch_deg, {n, "deg", false, "mean tilt"});
    w.write(g + "/rotor_speed_radps", s.rotor_speed_radps,
            {n, "rad/s", false, "mean rotor speed (bemt)"});
    w.write(g + "/crashed", std::span<const std::int32_t>(s.crashed), {n, "1", false, ""});
    w.attr(g, "power_source", s.power_source);
    w.attr(g, "payload", s.payload);
    w.attr(g, "mass_kg", s.mass_kg);
    w.attr(g, "rotor_disc_area_m2", s.rotor_disc_area_m2);
    w.attr(g, "table", speed_sweep_table(s));
  }
  for (const StaticPowerComparison& c : statics) {
    const std::string g = "/" + c.vehicle + "/static_power";
    const std::vector<std::uint64_t> n{static_cast<std::uint64_t>(c.weight_kg.size())};
    w.write(g + "/weight_kg", c.weight_kg, {n, "kg", false, "total static thrust / g"});
    w.write(g + "/power_physics_w", c.power_physics_w,
            {n, "W", false, "bemt: 4 rotors' electrical power, bus at 50 % charge OCV"});
    w.write(g + "/power_fit_w", c.power_fit_w, {n, "W", false, "Table I fit, eq. (17)"});
    w.write(g + "/saturated", std::span<const std::int32_t>(c.saturated), {n, "1", false, ""});
    w.attr(g, "motor_fit", c.motor_fit);
  }
  w.attr("/", "skyrelay_version", std::string(SKYRELAY_VERSION));
  std::string table = validation_table(results);
  for (const SpeedSweep& s : sweeps) table += "\n" + speed_sweep_table(s);
  for (const StaticPowerComparison& c : statics) table += "\n" + static_power_table(c);
  w.attr("/", "table", table);
  w.commit();
}

ValidationReport run_validation(const std::vector<std::string>& overrides) {
  std::vector<std::string> sets;
  std::string vehicle;
  const std::string key = "uav.vehicle=";
  for (const std::string& s : overrides) {
    if (s.rfind(key, 0) == 0) {
      vehicle = s.substr(key.size());
    } else {
      sets.push_back(s);
    }
  }
  // The manoeuvres' "paper" column is eq. (14): priced by the paper's model unless --set says
  // otherwise (a later --set wins).
  sets.insert(sets.begin(), "planner.power_model=paper");
  const scenarios::Scenario base = scenarios::load_default_scenario(sets);
  ValidationReport report;
  report.manoeuvres = validate(canonical_manoeuvres(base));
  const std::vector<std::string> vehicles = vehicle.empty() || vehicle == "auto"
                                                ? sweep_vehicles(base)
                                                : std::vector<std::string>{vehicle};
  for (const std::string& v : vehicles) {
    const scenarios::Scenario s = sweep_scenario(base, v);
    report.sweeps.push_back(speed_sweep(s));
    if (v == "mn505s" || v == "at4130") {
      report.statics.push_back(
          static_power_comparison(s, {2.0, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0}));
    }
  }
  return report;
}

std::string validation_report_text(const ValidationReport& report) {
  std::string text = validation_table(report.manoeuvres);
  for (const auto& s : report.sweeps) {
    text += "\n";
    text += speed_sweep_table(s);
  }
  for (const auto& c : report.statics) {
    text += "\n";
    text += static_power_table(c);
  }
  return text;
}

}  // namespace skyrelay::cosim
