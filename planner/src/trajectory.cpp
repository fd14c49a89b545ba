#include "skyrelay/planner/trajectory.hpp"

#include <algorithm>
#include <cmath>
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

}  // namespace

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
                                                  double altitude_m) {
  std::vector<Eigen::Vector3d> q;
  if (slots <= 0) return q;
  const auto pts = path_polyline(shape, size_m, start_xy_m);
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

double battery_exact_size_m(const Problem& problem, Shape shape, int slots) {
  const PowerParams& pw = problem.power;
  const double relay_bound_w =
      problem.link.payload == radio::Payload::fdr ? problem.link.fdr.relay_max_power_w : 0.0;
  const Eigen::Vector2d start = problem.bs_world_m.head<2>();
  auto fits = [&](double size_m) {
    const auto q = benchmark_trajectory(shape, slots, size_m, start, problem.altitude_m);
    const auto v = slot_speeds_mps(q, pw.slot_s);
    double e_j = 0.0;
    for (double vn : v) {
      if (vn > pw.max_speed_mps * (1.0 + 1e-12)) return false;
      e_j += slot_power_w(pw, vn, relay_bound_w) * pw.slot_s;
    }
    return e_j <= pw.battery_j;
  };
  if (slots < 1 || !fits(0.0)) return -1.0;
  const double r_max = 0.5 * problem.area_side_m;
  if (shape == Shape::hover) return 0.0;
  if (fits(r_max)) return r_max;
  double lo = 0.0, hi = r_max;  // energy grows with the size (speeds scale with R)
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
  plan.position_m =
      benchmark_trajectory(shape, slots, size_m, problem.bs_world_m.head<2>(), problem.altitude_m);
  detail::schedule_plan(problem, plan, schedule, milp);
  plan.summary.size_m = size_m;
  plan.summary.init = to_string(shape);
  return plan;
}

}  // namespace skyrelay::planner
