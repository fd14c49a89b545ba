#include "skyrelay/planner/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "detail.hpp"
#include "skyrelay/common/units.hpp"

namespace skyrelay::planner {
namespace {

constexpr int kCurveSamples = 2048;  // polyline resolution of curved parts

// Dense polyline of the closed path in the xy-plane.
std::vector<Eigen::Vector2d> path_polyline(Shape shape, double size_m,
                                           const Eigen::Vector2d& start) {
  std::vector<Eigen::Vector2d> pts{start};
  const double r = std::max(size_m, 0.0);
  const Eigen::Vector2d right(r, 0.0);
  switch (shape) {
    case Shape::hover:
      break;
    case Shape::circle:
      pts.push_back(right);
      for (int i = 1; i <= kCurveSamples; ++i) {
        const double th = 2.0 * kPi * i / kCurveSamples;
        pts.emplace_back(r * std::cos(th), r * std::sin(th));
      }
      break;
    case Shape::rhombus:
      pts.push_back(right);
      pts.emplace_back(0.0, r);
      pts.emplace_back(-r, 0.0);
      pts.emplace_back(0.0, -r);
      pts.push_back(right);
      break;
    case Shape::spiral:
      pts.emplace_back(0.0, 0.0);
      for (int i = 1; i <= kCurveSamples; ++i) {
        const double th = 2.0 * kPi * i / kCurveSamples;
        const double rad = r * th / (2.0 * kPi);
        pts.emplace_back(rad * std::cos(th), rad * std::sin(th));
      }
      break;
  }
  pts.push_back(start);
  return pts;
}

// The path resampled so that no segment is longer than kResampleM (vertices kept). A path of one
// segment is split in two at least: its ends are at rest, and a segment between two vertices at
// rest would take no time in the profile (constant acceleration from 0 to 0).
constexpr double kResampleM = 1.0;
std::vector<Eigen::Vector2d> resampled(const std::vector<Eigen::Vector2d>& path) {
  std::vector<Eigen::Vector2d> out{path.front()};
  std::size_t segments = 0;
  for (std::size_t i = 1; i < path.size(); ++i) segments += (path[i] - path[i - 1]).norm() > 1e-12;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double len = (path[i] - path[i - 1]).norm();
    if (len <= 1e-12) continue;
    const int pieces =
        std::max(segments == 1 ? 2 : 1, static_cast<int>(std::ceil(len / kResampleM)));
    for (int j = 1; j < pieces; ++j) {
      out.push_back(path[i - 1] + (path[i] - path[i - 1]) * (static_cast<double>(j) / pieces));
    }
    out.push_back(path[i]);  // the vertex itself, exactly
  }
  return out;
}

// Speed profile of a resampled path: the largest speeds at the vertices under the limits and a
// cap, rest at both ends, and the time of each segment (constant acceleration on it).
struct Profile {
  std::vector<double> s_m, v_mps, t_s;
};

// Time of a segment of length ds flown at constant acceleration from v0 to v1 [s].
double segment_time_s(double ds, double v0, double v1) {
  const double v_sum = v0 + v1;
  return v_sum > 0.0 ? 2.0 * ds / v_sum : 0.0;
}

// The profile without a cap (arc lengths and speeds; no times).
Profile free_profile(const std::vector<Eigen::Vector2d>& p, const std::vector<double>& v_corner,
                     double a_tan) {
  const std::size_t m = p.size();
  Profile out;
  out.s_m.assign(m, 0.0);
  out.v_mps.assign(m, 0.0);
  for (std::size_t i = 1; i < m; ++i) out.s_m[i] = out.s_m[i - 1] + (p[i] - p[i - 1]).norm();
  for (std::size_t i = 1; i + 1 < m; ++i) out.v_mps[i] = v_corner[i];
  for (std::size_t i = 1; i < m; ++i) {
    const double ds = out.s_m[i] - out.s_m[i - 1];
    out.v_mps[i] =
        std::min(out.v_mps[i], std::sqrt(out.v_mps[i - 1] * out.v_mps[i - 1] + 2.0 * a_tan * ds));
  }
  for (std::size_t i = m - 1; i-- > 0;) {
    const double ds = out.s_m[i + 1] - out.s_m[i];
    out.v_mps[i] =
        std::min(out.v_mps[i], std::sqrt(out.v_mps[i + 1] * out.v_mps[i + 1] + 2.0 * a_tan * ds));
  }
  return out;
}

// The profile under a cap is the free one clipped at the cap: where the clip binds, each pass's
// bound sqrt(v^2 + 2 a ds) of a clipped v is at least the cap, so clipping commutes with both
// passes. The search over the cap (retime_path) thus runs the passes once, and each trial cap
// costs one pass of divisions instead of three with square roots (the planner's exhaustive N
// search spent 73 % of its time in those passes).
Profile capped(const Profile& free, double v_cap) {
  Profile out;
  out.s_m = free.s_m;
  out.v_mps.resize(free.v_mps.size());
  out.t_s.assign(free.v_mps.size(), 0.0);
  for (std::size_t i = 0; i < out.v_mps.size(); ++i) out.v_mps[i] = std::min(v_cap, free.v_mps[i]);
  for (std::size_t i = 1; i < out.t_s.size(); ++i) {
    out.t_s[i] = out.t_s[i - 1] +
                 segment_time_s(out.s_m[i] - out.s_m[i - 1], out.v_mps[i - 1], out.v_mps[i]);
  }
  return out;
}

// capped(free, v_cap).t_s.back() without building the profile (the same sum, in the same order).
double capped_duration_s(const Profile& free, double v_cap) {
  double t_s = 0.0;
  for (std::size_t i = 1; i < free.s_m.size(); ++i) {
    t_s += segment_time_s(free.s_m[i] - free.s_m[i - 1], std::min(v_cap, free.v_mps[i - 1]),
                          std::min(v_cap, free.v_mps[i]));
  }
  return t_s;
}

// Corner speed limits: sqrt(a_n r) with r the shorter adjacent segment over the turning angle,
// and the waypoints' own limit. Sampled on the polyline, a vertex turned by theta at speed v
// changes the velocity at once by 2 v sin(theta / 2); a second difference over one slot adds
// that step (at most) to the tangential part a_t delta_t, so it stays within a_max delta_t when
// 2 v sin(theta / 2) <= (a_max - a_t) delta_t. Sharp corners are then near stops.
std::vector<double> corner_speeds(const std::vector<Eigen::Vector2d>& p, double a_n,
                                  const FlightLimits& limits) {
  const double kink_step_mps = std::max(0.0, limits.max_accel_mps2 - a_n) * limits.slot_s;
  std::vector<double> v(p.size(), 1e300);
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const Eigen::Vector2d d0 = p[i] - p[i - 1], d1 = p[i + 1] - p[i];
    const double turn = std::atan2(std::abs(d0.x() * d1.y() - d0.y() * d1.x()), d0.dot(d1));
    if (turn > 1e-12) {
      v[i] = std::min(std::sqrt(a_n * std::min(d0.norm(), d1.norm()) / turn),
                      kink_step_mps / (2.0 * std::sin(0.5 * turn)));
    }
  }
  return v;
}

// Tangential acceleration limit of a resampled path: a_max / sqrt 2 where the path turns (the
// normal part takes the rest), the whole a_max on a straight path, whose waypoints' second
// differences are then purely tangential (|s(t + dt) - 2 s(t) + s(t - dt)| <= a_t dt^2).
double tangential_limit_mps2(const std::vector<Eigen::Vector2d>& p, const FlightLimits& limits) {
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const Eigen::Vector2d d0 = p[i] - p[i - 1], d1 = p[i + 1] - p[i];
    if (std::abs(d0.x() * d1.y() - d0.y() * d1.x()) > 1e-9 * d0.norm() * d1.norm() ||
        d0.dot(d1) < 0.0) {
      return limits.max_accel_mps2 / std::sqrt(2.0);
    }
  }
  return limits.max_accel_mps2;
}

}  // namespace

FlightLimits flight_limits(const PowerParams& power) {
  return {power.max_speed_mps, power.max_accel_mps2, power.slot_s};
}

double min_flight_time_s(const std::vector<Eigen::Vector2d>& path_xy_m,
                         const FlightLimits& limits) {
  if (path_xy_m.empty()) return 0.0;
  const std::vector<Eigen::Vector2d> p = resampled(path_xy_m);
  if (p.size() < 2) return 0.0;
  const double a_n = limits.max_accel_mps2 / std::sqrt(2.0);
  return capped_duration_s(
      free_profile(p, corner_speeds(p, a_n, limits), tangential_limit_mps2(p, limits)),
      limits.max_speed_mps);
}

std::vector<Eigen::Vector2d> retime_path(const std::vector<Eigen::Vector2d>& path_xy_m, int moves,
                                         double slot_s, const FlightLimits& limits) {
  if (path_xy_m.empty() || moves < 0) return {};
  const std::vector<Eigen::Vector2d> p = resampled(path_xy_m);
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<std::size_t>(moves) + 1);
  if (p.size() < 2) {  // no length: every waypoint at the start
    out.assign(static_cast<std::size_t>(moves) + 1, p.front());
    return out;
  }
  if (moves == 0) return {};
  // The corners' normal limit is a_max / sqrt 2 whatever the tangential one: a path that turns
  // by less than the straightness test allows changes its velocity by a negligible step there.
  const std::vector<double> v_corner = corner_speeds(p, limits.max_accel_mps2 / std::sqrt(2.0), limits);
  const double duration_s = moves * slot_s;
  const Profile free = free_profile(p, v_corner, tangential_limit_mps2(p, limits));
  Profile prof = capped(free, limits.max_speed_mps);
  if (prof.t_s.back() > duration_s * (1.0 + 1e-9)) return {};
  // The flight time falls as the cap rises (never below L / cap): find the cap of the exact
  // duration by regula falsi with the Illinois modification on [L / T, v_max], which converges
  // superlinearly where bisection needed ~50 full profiles.
  if (prof.t_s.back() < duration_s) {
    auto excess = [&](double cap) { return capped_duration_s(free, cap) - duration_s; };
    double lo = prof.s_m.back() / duration_s, hi = limits.max_speed_mps;
    double f_lo = excess(lo), f_hi = prof.t_s.back() - duration_s;
    int side = 0;
    for (int it = 0; it < 100 && f_lo > 0.0 && hi - lo > 1e-12 * limits.max_speed_mps; ++it) {
      const double mid = std::clamp(hi - f_hi * (hi - lo) / (f_hi - f_lo), lo, hi);
      const double f_mid = excess(mid);
      if (std::abs(f_mid) <= 1e-12 * duration_s) {
        hi = mid;
        f_hi = f_mid;
        break;
      }
      if (f_mid > 0.0) {
        lo = mid, f_lo = f_mid;
        if (side == -1) f_hi *= 0.5;
        side = -1;
      } else {
        hi = mid, f_hi = f_mid;
        if (side == 1) f_lo *= 0.5;
        side = 1;
      }
    }
    prof = capped(free, hi);
  }
  // Sample at t_n = n slot_s, scaled onto the profile's own duration (equal to within 1e-12).
  const double scale = prof.t_s.back() / duration_s;
  std::size_t seg = 1;
  out.push_back(p.front());
  for (int n = 1; n < moves; ++n) {
    const double t = n * slot_s * scale;
    while (seg + 1 < p.size() && prof.t_s[seg] < t) ++seg;
    const double ds = prof.s_m[seg] - prof.s_m[seg - 1];
    const double v0 = prof.v_mps[seg - 1], v1 = prof.v_mps[seg];
    const double dt = prof.t_s[seg] - prof.t_s[seg - 1];
    const double tau = std::clamp(t - prof.t_s[seg - 1], 0.0, dt);
    const double acc = dt > 0.0 ? (v1 - v0) / dt : 0.0;
    const double along =
        ds > 0.0 ? std::clamp((v0 * tau + 0.5 * acc * tau * tau) / ds, 0.0, 1.0) : 0.0;
    out.push_back(p[seg - 1] + along * (p[seg] - p[seg - 1]));
  }
  out.push_back(p.back());
  return out;
}

std::string to_string(Shape s) {
  switch (s) {
    case Shape::hover:
      return "hover";
    case Shape::circle:
      return "circle";
    case Shape::rhombus:
      return "rhombus";
    case Shape::spiral:
      return "spiral";
  }
  return "?";
}

double benchmark_path_length_m(Shape shape, double size_m, const Eigen::Vector2d& start_xy_m) {
  const auto pts = path_polyline(shape, size_m, start_xy_m);
  double len = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) len += (pts[i] - pts[i - 1]).norm();
  return len;
}

std::vector<Eigen::Vector3d> benchmark_trajectory(Shape shape, int slots, double size_m,
                                                  const Eigen::Vector2d& start_xy_m,
                                                  double altitude_m, const FlightLimits& limits) {
  std::vector<Eigen::Vector3d> q;
  if (slots <= 0) return q;
  const auto pts = path_polyline(shape, size_m, start_xy_m);
  if (limits.max_accel_mps2 < 1e300) {
    // Flown from rest to rest under the limits.
    if (slots == 1) return {Eigen::Vector3d(start_xy_m.x(), start_xy_m.y(), altitude_m)};
    for (const Eigen::Vector2d& p : retime_path(pts, slots - 1, limits.slot_s, limits)) {
      q.emplace_back(p.x(), p.y(), altitude_m);
    }
    if (!q.empty()) q.back() = q.front();  // C1 exactly
    return q;
  }
  std::vector<double> cum(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) cum[i] = cum[i - 1] + (pts[i] - pts[i - 1]).norm();
  const double total = cum.back();
  q.reserve(static_cast<std::size_t>(slots));
  std::size_t seg = 1;
  for (int n = 0; n < slots; ++n) {
    // Slot n sits at arc length total * n / (N - 1); the last one is back at the start.
    const double s = slots > 1 ? total * n / (slots - 1) : 0.0;
    while (seg + 1 < pts.size() && cum[seg] < s) ++seg;
    Eigen::Vector2d p = start_xy_m;
    if (n > 0 && n < slots - 1 && total > 0.0) {
      const double len = cum[seg] - cum[seg - 1];
      const double w = len > 0.0 ? std::clamp((s - cum[seg - 1]) / len, 0.0, 1.0) : 0.0;
      p = (1.0 - w) * pts[seg - 1] + w * pts[seg];
    }
    q.emplace_back(p.x(), p.y(), altitude_m);
  }
  return q;
}

namespace {

// Energy of q for any schedule: eq. (14) with planner.power_model's thrust (eq. (17) for
// `paper`, the kinematic thrust, where corners cost more, for `kinematic`, Zeng's eq. (12) for
// `zeng`), with the FDR relay at its bound P_max in every slot.
double energy_bound_j(const Problem& problem, const std::vector<Eigen::Vector3d>& q) {
  const PowerParams& pw = problem.power;
  const double relay_bound_w =
      problem.link.payload == radio::Payload::fdr ? problem.link.fdr.relay_max_power_w : 0.0;
  double e_j = 0.0;
  for (double t_w : slot_thrust_powers_w(pw, pw.model, q)) {
    e_j += slot_power_from_thrust_w(pw, t_w, relay_bound_w) * pw.slot_s;
  }
  return e_j;
}

}  // namespace

double battery_exact_size_m(const Problem& problem, Shape shape, int slots) {
  const PowerParams& pw = problem.power;
  const Eigen::Vector2d start = problem.bs_world_m.head<2>();
  auto fits = [&](double size_m) {
    const auto q =
        benchmark_trajectory(shape, slots, size_m, start, problem.altitude_m, flight_limits(pw));
    if (q.empty()) return false;  // not flyable in N - 1 moves under the limits
    for (double vn : slot_speeds_mps(q, pw.slot_s)) {
      if (vn > pw.max_speed_mps * (1.0 + 1e-12)) return false;
    }
    return energy_bound_j(problem, q) <= pw.battery_j;
  };
  if (slots < 1 || !fits(0.0)) return -1.0;
  const double r_max = 0.5 * problem.area_side_m;
  if (shape == Shape::hover) return 0.0;
  if (fits(r_max)) return r_max;
  // Speeds scale with the size. The energy grows with it (paper, kinematic) or falls and then
  // rises (zeng: forward flight is cheaper than hover up to some speed); either way the sizes
  // that fit form [0, r*] since hovering fits, and the bisection only ever keeps a fitting lo.
  double lo = 0.0, hi = r_max;
  for (int it = 0; it < 60 && hi - lo > 1e-6; ++it) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

Plan benchmark_plan(const Problem& problem, Shape shape, int slots, ScheduleKind schedule,
                    const MilpOptions& milp) {
  const double size_m = battery_exact_size_m(problem, shape, slots);
  if (size_m < 0.0) {
    std::ostringstream msg;
    msg << to_string(shape) << ": " << slots << " slots do not fit the battery of "
        << problem.power.battery_j / 3600.0 << " Wh even when hovering";
    throw PlanError(msg.str());
  }
  Plan plan;
  plan.slot_s = problem.power.slot_s;
  plan.position_m = benchmark_trajectory(shape, slots, size_m, problem.bs_world_m.head<2>(),
                                         problem.altitude_m, flight_limits(problem.power));
  detail::schedule_plan(problem, plan, schedule, milp);
  plan.summary.size_m = size_m;
  plan.summary.init = to_string(shape);
  return plan;
}

namespace {

constexpr int kHoverScanPoints = 101;  // points on the BS -> GN segment
constexpr double kStopMergeM = 1.0;    // hover points closer than this share a stop
constexpr int kSpeedScan = 16;         // descending speed scan before the bisection
constexpr int kBisections = 40;
constexpr int kHoverGrid = 41;  // max_min_hover_point's grid per axis

// Largest t in [0, 1] with a + t d inside the box [-half, half]^2 (a inside).
double box_exit(const Eigen::Vector2d& a, const Eigen::Vector2d& d, double half) {
  double t = 1.0;
  for (int i = 0; i < 2; ++i) {
    if (d[i] > 0.0) t = std::min(t, (half - a[i]) / d[i]);
    if (d[i] < 0.0) t = std::min(t, (-half - a[i]) / d[i]);
  }
  return std::clamp(t, 0.0, 1.0);
}

// Length of the closed path BS -> p[order[0]] -> ... -> BS.
double closed_length_m(const Eigen::Vector2d& bs, const std::vector<Eigen::Vector2d>& p,
                       const std::vector<int>& order) {
  double len = 0.0;
  Eigen::Vector2d prev = bs;
  for (int k : order) {
    len += (p[static_cast<std::size_t>(k)] - prev).norm();
    prev = p[static_cast<std::size_t>(k)];
  }
  return len + (bs - prev).norm();
}

struct Stop {
  Eigen::Vector2d xy;
  std::vector<int> gns;  // the first one owns the arrival waypoint
};

// One candidate flight of the tour at hover-point scale `scale` and cruise speed v.
struct TourBuild {
  std::vector<Stop> stops;
  std::vector<double> rate_bps;  // per GN, at its stop
};

TourBuild tour_stops(const Problem& problem, const Tour& tour, double toward_reach,
                     double scale) {
  TourBuild b;
  const Eigen::Vector2d bs = problem.bs_world_m.head<2>();
  for (int k : tour.order) {
    const Eigen::Vector2d hk = tour.hover_m[static_cast<std::size_t>(k)].head<2>();
    const Eigen::Vector2d rk = tour.reach_m[static_cast<std::size_t>(k)].head<2>();
    const Eigen::Vector2d h = bs + scale * (hk + toward_reach * (rk - hk) - bs);
    if (!b.stops.empty() && (b.stops.back().xy - h).norm() < kStopMergeM) {
      b.stops.back().gns.push_back(k);
    } else {
      b.stops.push_back({h, {k}});
    }
  }
  b.rate_bps.assign(problem.gn_world_m.size(), 0.0);
  for (const Stop& st : b.stops) {
    const Eigen::Vector3d q(st.xy.x(), st.xy.y(), problem.altitude_m);
    for (int k : st.gns) {
      b.rate_bps[static_cast<std::size_t>(k)] =
          radio::evaluate(problem.link, problem.gn_world_m[static_cast<std::size_t>(k)], q,
                          problem.bs_world_m)
              .rate_bps;
    }
  }
  return b;
}

// The flown path: BS, the stops in order, BS.
std::vector<Eigen::Vector2d> leg_ends(const Problem& problem, const TourBuild& b) {
  const Eigen::Vector2d bs = problem.bs_world_m.head<2>();
  std::vector<Eigen::Vector2d> ends{bs};
  for (const Stop& st : b.stops) ends.push_back(st.xy);
  ends.push_back(bs);
  return ends;
}

// Waypoints of the stops flown at speed v in N slots, or false if the legs need more
// than the N - 1 moves. hover_slots gets the per-GN split of the hover waypoints.
bool fly_stops(const Problem& problem, const TourBuild& b, double speed_mps, int slots,
               std::vector<Eigen::Vector3d>& q, std::vector<int>& hover_slots) {
  const Eigen::Vector2d bs = problem.bs_world_m.head<2>();
  // Each leg is flown from rest to rest (the UAV hovers at every stop) under the limits,
  // with cruise speed at most speed_mps.
  FlightLimits limits = flight_limits(problem.power);
  limits.max_speed_mps = speed_mps;
  const double slot_s = problem.power.slot_s;
  const std::vector<Eigen::Vector2d> ends = leg_ends(problem, b);
  std::vector<int> steps(ends.size() - 1, 0);
  long moves = 0;
  for (std::size_t j = 0; j + 1 < ends.size(); ++j) {
    const double len = (ends[j + 1] - ends[j]).norm();
    if (len <= 1e-9) continue;  // coincident: no move
    if (!(speed_mps > 0.0)) return false;
    const double need =
        std::ceil(min_flight_time_s({ends[j], ends[j + 1]}, limits) / slot_s * (1.0 - 1e-12));
    if (need > static_cast<double>(slots)) return false;
    steps[j] = static_cast<int>(need);
    moves += steps[j];
  }
  if (slots < 1 || moves > slots - 1) return false;
  // Water-filling of the hover slots: each extra slot goes to the GN with the fewest hover
  // bits, which maximises min_k n_k R_k (the exact schedule for constant rates).
  const std::size_t k_count = problem.gn_world_m.size();
  hover_slots.assign(k_count, 0);
  for (const Stop& st : b.stops) hover_slots[static_cast<std::size_t>(st.gns.front())] = 1;
  int spare = slots - 1 - static_cast<int>(moves);
  for (; spare > 0; --spare) {
    int best = -1;
    for (std::size_t k = 0; k < k_count; ++k) {
      if (!(b.rate_bps[k] > 0.0)) continue;
      const double bits = hover_slots[k] * b.rate_bps[k];
      if (best < 0 || bits < hover_slots[static_cast<std::size_t>(best)] *
                                 b.rate_bps[static_cast<std::size_t>(best)]) {
        best = static_cast<int>(k);
      }
    }
    if (best < 0) break;  // nobody is served at any stop: the rest hovers at the BS
    ++hover_slots[static_cast<std::size_t>(best)];
  }
  const double z = problem.altitude_m;
  q.clear();
  q.reserve(static_cast<std::size_t>(slots));
  q.emplace_back(bs.x(), bs.y(), z);
  for (std::size_t j = 0; j + 1 < ends.size(); ++j) {
    if (steps[j] > 0) {
      const std::vector<Eigen::Vector2d> leg =
          retime_path({ends[j], ends[j + 1]}, steps[j], slot_s, limits);
      if (leg.empty()) return false;
      for (int i = 1; i <= steps[j]; ++i) {
        const Eigen::Vector2d& p = leg[static_cast<std::size_t>(i)];
        q.emplace_back(p.x(), p.y(), z);
      }
    }
    if (j + 1 == ends.size() - 1) break;  // back at the BS
    const Stop& st = b.stops[j];
    int extra = -1;  // the arrival waypoint is the stop's first
    for (int k : st.gns) extra += hover_slots[static_cast<std::size_t>(k)];
    for (int i = 0; i < extra; ++i) q.emplace_back(st.xy.x(), st.xy.y(), z);
  }
  // C1 exactly as benchmark_trajectory places it, and any unused slots above the BS.
  q.back() = Eigen::Vector3d(bs.x(), bs.y(), z);
  q.resize(static_cast<std::size_t>(slots), Eigen::Vector3d(bs.x(), bs.y(), z));
  return true;
}

// Fastest feasible flight of the stops (speed <= v_max, energy <= B_c); false if none.
bool fastest_flight(const Problem& problem, const TourBuild& b, int slots, TourTrajectory& out) {
  const PowerParams& pw = problem.power;
  std::vector<Eigen::Vector3d> q;
  std::vector<int> hover;
  auto fits = [&](double v) {
    return fly_stops(problem, b, v, slots, q, hover) && energy_bound_j(problem, q) <= pw.battery_j;
  };
  auto take = [&](double v) {
    fly_stops(problem, b, v, slots, q, hover);
    out.position_m = q;
    out.hover_slots = hover;
    out.speed_mps = v;
    return true;
  };
  const double v_max = pw.max_speed_mps;
  if (fits(v_max)) return take(v_max);
  // Slower flight costs less energy per metre but needs more moves: scan down to the
  // speed at which the path just takes all N - 1 slots, then bisect the last bracket.
  const std::vector<Eigen::Vector2d> ends = leg_ends(problem, b);
  double len = 0.0;
  for (std::size_t j = 0; j + 1 < ends.size(); ++j) len += (ends[j + 1] - ends[j]).norm();
  if (slots < 2 || !(len > 0.0)) return false;
  const double v_floor = std::min(v_max, len / ((slots - 1) * pw.slot_s));
  double hi = v_max;
  for (int i = 1; i <= kSpeedScan; ++i) {
    const double v = v_max - (v_max - v_floor) * i / kSpeedScan;
    if (!fits(v)) {
      hi = v;
      continue;
    }
    double lo = v;
    for (int it = 0; it < kBisections && hi - lo > 1e-6 * v_max; ++it) {
      const double mid = 0.5 * (lo + hi);
      (fits(mid) ? lo : hi) = mid;
    }
    return take(lo);
  }
  return false;
}

}  // namespace

Tour make_tour(const Problem& problem) {
  Tour t;
  const std::size_t k_count = problem.gn_world_m.size();
  const double half = 0.5 * problem.area_side_m;
  const Eigen::Vector2d bs = problem.bs_world_m.head<2>();
  const bool bs_inside = std::abs(bs.x()) <= half && std::abs(bs.y()) <= half;
  std::vector<Eigen::Vector2d> xy(k_count);
  for (std::size_t k = 0; k < k_count; ++k) {
    const Eigen::Vector3d& g = problem.gn_world_m[k];
    const Eigen::Vector2d d = g.head<2>() - bs;
    const double t_max = bs_inside ? box_exit(bs, d, half) : 1.0;
    double best_snr = -1.0;
    const double reach_snr = problem.link.params.snr_threshold * db_to_linear(kTourReachMarginDb);
    std::optional<Eigen::Vector2d> reach;
    for (int i = 0; i < kHoverScanPoints; ++i) {
      const Eigen::Vector2d p =
          (bs + d * (t_max * i / (kHoverScanPoints - 1))).cwiseMax(-half).cwiseMin(half);
      const radio::LinkSample s = radio::evaluate(
          problem.link, g, Eigen::Vector3d(p.x(), p.y(), problem.altitude_m), problem.bs_world_m);
      if (s.snr > best_snr) best_snr = s.snr, xy[k] = p;
      if (!reach && s.snr >= reach_snr) reach = p;
    }
    t.hover_m.emplace_back(xy[k].x(), xy[k].y(), problem.altitude_m);
    const Eigen::Vector2d r = reach.value_or(xy[k]);
    t.reach_m.emplace_back(r.x(), r.y(), problem.altitude_m);
    t.hover_rate_bps.push_back(
        radio::evaluate(problem.link, g, t.hover_m.back(), problem.bs_world_m).rate_bps);
  }
  // Nearest neighbour from the BS.
  std::vector<bool> used(k_count, false);
  Eigen::Vector2d at = bs;
  for (std::size_t n = 0; n < k_count; ++n) {
    int best = -1;
    double best_d = 0.0;
    for (std::size_t k = 0; k < k_count; ++k) {
      const double d = (xy[k] - at).norm();
      if (!used[k] && (best < 0 || d < best_d)) best = static_cast<int>(k), best_d = d;
    }
    used[static_cast<std::size_t>(best)] = true;
    t.order.push_back(best);
    at = xy[static_cast<std::size_t>(best)];
  }
  // 2-opt on the closed path with the BS fixed as its start: reverse order[i..j] while
  // that shortens the path (first improvement, in index order).
  auto node = [&](int i) -> const Eigen::Vector2d& {
    return i < 0 || i >= static_cast<int>(k_count)
               ? bs
               : xy[static_cast<std::size_t>(t.order[static_cast<std::size_t>(i)])];
  };
  const int kc = static_cast<int>(k_count);
  for (int pass = 0; pass < 100; ++pass) {
    bool improved = false;
    for (int i = 0; i + 1 < kc; ++i) {
      for (int j = i + 1; j < kc; ++j) {
        const double delta = (node(i - 1) - node(j)).norm() + (node(i) - node(j + 1)).norm() -
                             (node(i - 1) - node(i)).norm() - (node(j) - node(j + 1)).norm();
        if (delta < -1e-9) {
          std::reverse(t.order.begin() + i, t.order.begin() + j + 1);
          improved = true;
        }
      }
    }
    if (!improved) break;
  }
  t.length_m = closed_length_m(bs, xy, t.order);
  return t;
}

TourTrajectory tour_trajectory(const Problem& problem, const Tour& tour, int slots) {
  TourTrajectory out;
  if (slots < 1) return out;
  if (fastest_flight(problem, tour_stops(problem, tour, 0.0, 1.0), slots, out)) {
    out.scale = 1.0;
    return out;
  }
  // The stops towards the reach points: each stays within reach of its GN, and the path
  // shortens (a reach point is nearer the BS than its hover point). Bisect for the least move
  // that flies.
  if (fastest_flight(problem, tour_stops(problem, tour, 1.0, 1.0), slots, out)) {
    out.scale = 1.0;
    out.toward_reach = 1.0;
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < kBisections && hi - lo > 1e-4; ++it) {
      const double mid = 0.5 * (lo + hi);
      TourTrajectory trial;
      if (fastest_flight(problem, tour_stops(problem, tour, mid, 1.0), slots, trial)) {
        trial.scale = 1.0;
        trial.toward_reach = mid;
        out = std::move(trial);
        hi = mid;
      } else {
        lo = mid;
      }
    }
    return out;
  }
  // Scale 0 is hovering above the BS (every stop there). The energy and the path grow
  // with the scale, so bisect for the largest scale of the reach points that still flies.
  TourTrajectory at_zero;
  const TourBuild zero = tour_stops(problem, tour, 1.0, 0.0);
  std::vector<int> hover;
  if (!fly_stops(problem, zero, problem.power.max_speed_mps, slots, at_zero.position_m, hover) ||
      energy_bound_j(problem, at_zero.position_m) > problem.power.battery_j) {
    return {};
  }
  at_zero.hover_slots = hover;
  at_zero.speed_mps = 0.0;
  at_zero.scale = 0.0;
  at_zero.toward_reach = 1.0;
  out = at_zero;
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < kBisections && hi - lo > 1e-4; ++it) {
    const double mid = 0.5 * (lo + hi);
    TourTrajectory trial;
    if (fastest_flight(problem, tour_stops(problem, tour, 1.0, mid), slots, trial)) {
      trial.scale = mid;
      trial.toward_reach = 1.0;
      out = std::move(trial);
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return out;
}

Eigen::Vector3d max_min_hover_point(const Problem& problem) {
  const double half = 0.5 * problem.area_side_m;
  const std::size_t k_count = problem.gn_world_m.size();
  // Hovering at p for the whole flight with the best TDMA split, GN k gets the share
  // (1 / R_k) / sum_j (1 / R_j) of the time: r_min is proportional to 1 / sum_k 1 / R_k(p).
  auto fair = [&](const Eigen::Vector2d& xy) {
    double inv = 0.0;
    const Eigen::Vector3d q(xy.x(), xy.y(), problem.altitude_m);
    for (std::size_t k = 0; k < k_count; ++k) {
      const double r = radio::evaluate(problem.link, problem.gn_world_m[k], q, problem.bs_world_m)
                           .rate_bps;
      if (!(r > 0.0)) return 0.0;
      inv += 1.0 / r;
    }
    return k_count > 0 ? 1.0 / inv : 0.0;
  };
  Eigen::Vector2d best = problem.bs_world_m.head<2>().cwiseMax(-half).cwiseMin(half);
  double best_v = fair(best);
  auto scan = [&](Eigen::Vector2d centre, double span, int points) {
    for (int i = 0; i < points; ++i) {
      for (int j = 0; j < points; ++j) {
        const Eigen::Vector2d xy =
            (centre + span * Eigen::Vector2d(2.0 * i / (points - 1) - 1.0,
                                             2.0 * j / (points - 1) - 1.0))
                .cwiseMax(-half)
                .cwiseMin(half);
        const double v = fair(xy);
        if (v > best_v) best_v = v, best = xy;  // scan order breaks ties
      }
    }
  };
  scan(Eigen::Vector2d::Zero(), half, kHoverGrid);
  const double cell = 2.0 * half / (kHoverGrid - 1);
  scan(best, cell, kHoverGrid / 2);  // refine around the best cell
  return {best.x(), best.y(), problem.altitude_m};
}

std::vector<Eigen::Vector3d> hover_point_trajectory(const Problem& problem,
                                                    const Eigen::Vector3d& point_m, int slots) {
  if (slots < 1) return {};
  const Eigen::Vector2d bs = problem.bs_world_m.head<2>();
  const std::size_t k_count = problem.gn_world_m.size();
  auto build = [&](double scale) {
    TourBuild b;
    Stop st{bs + scale * (point_m.head<2>() - bs), {}};
    for (std::size_t k = 0; k < k_count; ++k) st.gns.push_back(static_cast<int>(k));
    const Eigen::Vector3d q(st.xy.x(), st.xy.y(), problem.altitude_m);
    b.rate_bps.assign(k_count, 0.0);
    for (std::size_t k = 0; k < k_count; ++k) {
      b.rate_bps[k] =
          radio::evaluate(problem.link, problem.gn_world_m[k], q, problem.bs_world_m).rate_bps;
    }
    if (!st.gns.empty()) b.stops.push_back(std::move(st));
    return b;
  };
  TourTrajectory out;
  if (fastest_flight(problem, build(1.0), slots, out)) return out.position_m;
  // Towards the BS: the legs and their energy shrink with the scale.
  double lo = 0.0, hi = 1.0;
  std::vector<Eigen::Vector3d> best;
  std::vector<int> hover;
  if (!fly_stops(problem, build(0.0), problem.power.max_speed_mps, slots, best, hover) ||
      energy_bound_j(problem, best) > problem.power.battery_j) {
    return {};
  }
  for (int it = 0; it < kBisections && hi - lo > 1e-4; ++it) {
    const double mid = 0.5 * (lo + hi);
    TourTrajectory trial;
    if (fastest_flight(problem, build(mid), slots, trial)) {
      best = std::move(trial.position_m);
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return best;
}

Plan tour_plan(const Problem& problem, const Tour& tour, int slots, ScheduleKind schedule,
               const MilpOptions& milp) {
  TourTrajectory t = tour_trajectory(problem, tour, slots);
  if (t.position_m.empty()) {
    std::ostringstream msg;
    msg << "tour: " << slots << " slots do not fit the battery of "
        << problem.power.battery_j / 3600.0 << " Wh even when hovering";
    throw PlanError(msg.str());
  }
  Plan plan;
  plan.slot_s = problem.power.slot_s;
  plan.position_m = std::move(t.position_m);
  detail::schedule_plan(problem, plan, schedule, milp);
  plan.summary.init = "tour";
  std::ostringstream term;
  term << "tour: " << tour.order.size() << " stops at scale " << t.scale << ", "
       << t.toward_reach << " of the way to the reach points, " << t.speed_mps << " m/s";
  plan.summary.termination = term.str();
  return plan;
}

Plan tour_plan(const Problem& problem, int slots, ScheduleKind schedule, const MilpOptions& milp) {
  return tour_plan(problem, make_tour(problem), slots, schedule, milp);
}

}  // namespace skyrelay::planner
