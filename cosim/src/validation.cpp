#include "skyrelay/cosim/validation.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "flatten.hpp"
#include "skyrelay/common/units.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/planner/power.hpp"
#include "skyrelay/scenarios/model.hpp"

namespace skyrelay::cosim {
namespace {

// Arc-length parameterised polyline.
struct Polyline {
  std::vector<Eigen::Vector2d> p;
  std::vector<double> s;  // cumulative length at each vertex

  explicit Polyline(std::vector<Eigen::Vector2d> points) : p(std::move(points)) {
    s.assign(p.size(), 0.0);
    for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  }
  double length() const { return s.back(); }
  Eigen::Vector2d at(double arc) const {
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

}  // namespace

std::vector<Eigen::Vector3d> waypoints_along(const std::vector<Eigen::Vector2d>& polyline,
                                             const std::vector<std::size_t>& stops,
                                             double speed_mps, double accel_mps2, double altitude_m,
                                             double slot_s) {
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
  auto emit = [&] {
    const Eigen::Vector2d xy = path.at(arc);
    q.emplace_back(xy.x(), xy.y(), altitude_m);
  };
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
  emit();                            // and one slot at rest there: q[N-1] == q[0]
  q.back() = q.front();
  return q;
}

std::vector<Manoeuvre> canonical_manoeuvres(const scenarios::Scenario& base) {
  const scenarios::Scenario fdr =
      with(base, {"physics.engine=bullet", "payload.type=fdr", "payload.antennas=12"});
  const scenarios::Scenario ris =
      with(base, {"physics.engine=bullet", "payload.type=ris", "payload.elements=1000"});
  const double h = fdr.uav.altitude_m;
  const double dt = fdr.planner.slot_s;
  const Eigen::Vector3d above_bs(fdr.base_station.position_m.x(), fdr.base_station.position_m.y(),
                                 h);
  std::vector<Manoeuvre> set;
  set.push_back({"hover_ris_m1000", "60 s hover above the BS, RIS M = 1000 (MN505-s)", ris,
                 std::vector<Eigen::Vector3d>(static_cast<std::size_t>(60.0 / dt), above_bs), 0.0});
  set.push_back({"hover_fdr_an12", "60 s hover above the BS, FDR A_n = 12 (AT4130)", fdr,
                 std::vector<Eigen::Vector3d>(static_cast<std::size_t>(60.0 / dt), above_bs), 0.0});
  for (double v : {5.0, 10.0, 15.0}) {
    // Out and back along x: ramps at 1.5 m/s^2, 30 s of cruise each way, a stop at the far end.
    const double d = v * 30.0 + v * v / 1.5;
    std::ostringstream name, desc;
    name << "cruise_" << v << "mps";
    desc << "straight line out and back at " << v << " m/s (" << d << " m each way)";
    set.push_back({name.str(), desc.str(), fdr,
                   waypoints_along({{0, 0}, {d, 0}, {0, 0}}, {1}, v, 1.5, h, dt), v});
  }
  {
    const std::vector<Eigen::Vector2d> path = circle_path(150.0);
    set.push_back({"circle", "paper's circle benchmark, r = 150 m at 10 m/s, stops at the joints",
                   fdr, waypoints_along(path, {1, path.size() - 2}, 10.0, 1.5, h, dt), 0.0});
  }
  // Hard accelerations: the reference may use what the vehicle can give (T_max = 17 kg lifts
  // ~5 times the FDR's weight), so the plan is flown as timed rather than stretched.
  const scenarios::Scenario agile = with(fdr, {"physics.max_reference_accel_mps2=12"});
  set.push_back({"square_stops", "100 m square at 15 m/s, stopping at every corner (4 m/s^2)",
                 agile,
                 waypoints_along({{0, 0}, {100, 0}, {100, 100}, {0, 100}, {0, 0}}, {1, 2, 3}, 15.0,
                                 4.0, h, dt),
                 0.0});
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
  const planner::PowerParams& pw = problem.power;
  const std::vector<double> kin =
      planner::slot_thrust_powers_w(pw, planner::PowerModelKind::kinematic, plan.position_m);
  for (std::size_t n = 0; n < kin.size(); ++n) {
    r.slot_energy_paper_j.push_back(plan.slot_power_w[n] * plan.slot_s);
    r.slot_energy_kinematic_j.push_back(
        (kin[n] + pw.payload_fixed_power_w + pw.navigation_power_w) * plan.slot_s);
  }
  const std::vector<double> speed = plan.slot_speed_mps;

  const RunRecord run = fly_plan(m.scenario, std::move(plan));
  r.flown_s = run.flight_time_s;
  r.energy_physics_j = run.flown_energy_j;
  r.slot_energy_physics_j = run.slot_energy_flown_j;
  r.battery_depleted = run.battery_depleted_at_s >= 0.0;
  for (double e : r.slot_energy_paper_j) r.energy_paper_j += e;
  for (double e : r.slot_energy_kinematic_j) r.energy_kinematic_j += e;
  r.rel_error_paper = (r.energy_paper_j - r.energy_physics_j) / r.energy_physics_j;
  r.rel_error_kinematic = (r.energy_kinematic_j - r.energy_physics_j) / r.energy_physics_j;
  double sq = 0.0;
  for (std::size_t i = 0; i < run.trace.time_s.size(); ++i) {
    sq += (run.trace.position_m[i] - run.trace.reference_position_m[i]).squaredNorm();
  }
  r.tracking_rms_m = run.trace.time_s.empty() ? 0.0 : std::sqrt(sq / run.trace.time_s.size());
  r.time_s = run.trace.time_s;
  r.position_m = run.trace.position_m;
  r.reference_position_m = run.trace.reference_position_m;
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
  return r;
}

std::vector<ManoeuvreResult> validate(const std::vector<Manoeuvre>& set) {
  std::vector<ManoeuvreResult> out;
  out.reserve(set.size());
  for (const Manoeuvre& m : set) out.push_back(fly_manoeuvre(m));
  return out;
}

std::string validation_table(const std::vector<ManoeuvreResult>& results) {
  std::ostringstream o;
  o << std::fixed;
  o << std::left << std::setw(16) << "manoeuvre" << std::right << std::setw(9) << "plan s"
    << std::setw(9) << "flown s" << std::setw(13) << "physics kJ" << std::setw(11) << "paper kJ"
    << std::setw(9) << "err %" << std::setw(13) << "kinematic kJ" << std::setw(9) << "err %"
    << std::setw(11) << "track RMS" << std::setw(22) << "cruise paper/physics"
    << "\n";
  for (const ManoeuvreResult& r : results) {
    o << std::left << std::setw(16) << r.name << std::right << std::setprecision(1) << std::setw(9)
      << r.planned_s << std::setw(9) << r.flown_s << std::setprecision(2) << std::setw(13)
      << r.energy_physics_j / 1e3 << std::setw(11) << r.energy_paper_j / 1e3 << std::setw(9)
      << 100.0 * r.rel_error_paper << std::setw(13) << r.energy_kinematic_j / 1e3 << std::setw(9)
      << 100.0 * r.rel_error_kinematic << std::setprecision(3) << std::setw(9) << r.tracking_rms_m
      << " m";
    if (r.cruise_slots > 0) {
      o << std::setprecision(3) << std::setw(14)
        << r.cruise_energy_paper_j / r.cruise_energy_physics_j << " (" << r.cruise_slots
        << " slots)";
    }
    if (r.battery_depleted) o << "  BATTERY DEPLETED";
    o << "\n";
  }
  o << "err % = (model - physics) / physics. Physics: Bullet rigid body, motor curves = per-motor\n"
       "share of the paper's Table I fit, body drag C_d A, mean wind 2.5 m/s, no inflow model.\n";
  return o.str();
}

void write_validation_log(const std::filesystem::path& file,
                          const std::vector<ManoeuvreResult>& results) {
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
    w.write(g + "/time_s", r.time_s, {{t}, "s", true, ""});
    w.write(g + "/position_m", detail::flatten(r.position_m),
            {{t, 3}, "m", true, "flown, world frame"});
    w.write(g + "/reference_position_m", detail::flatten(r.reference_position_m),
            {{t, 3}, "m", true, "smoothed reference"});
    w.attr(g, "description", r.description);
    w.attr(g, "energy_physics_j", r.energy_physics_j);
    w.attr(g, "energy_paper_j", r.energy_paper_j);
    w.attr(g, "energy_kinematic_j", r.energy_kinematic_j);
    w.attr(g, "rel_error_paper", r.rel_error_paper);
    w.attr(g, "rel_error_kinematic", r.rel_error_kinematic);
    w.attr(g, "tracking_rms_m", r.tracking_rms_m);
    w.attr(g, "planned_s", r.planned_s);
    w.attr(g, "flown_s", r.flown_s);
    w.attr(g, "cruise_slots", static_cast<std::int64_t>(r.cruise_slots));
    w.attr(g, "cruise_energy_physics_j", r.cruise_energy_physics_j);
    w.attr(g, "cruise_energy_paper_j", r.cruise_energy_paper_j);
  }
  w.attr("/", "skyrelay_version", std::string(SKYRELAY_VERSION));
  w.attr("/", "table", validation_table(results));
  w.commit();
}

}  // namespace skyrelay::cosim
