#pragma once
// Benchmark trajectories of Fig. 2 (Sec. IV) and the search over (N, size) that
// spends the battery (C4 of P1) exactly.
//
// Size. Every shape is scaled by one length, size_m = R, measured from the area
// centre (the world origin, where the paper puts the BS):
//   circle:  line BS -> (R, 0), circle of radius R about the origin counter-clockwise,
//            line (R, 0) -> BS. The paper's Fig. 2a is R = L/2.
//   rhombus: line BS -> (R, 0), rhombus with vertices (R,0), (0,R), (-R,0), (0,-R)
//            counter-clockwise (side R sqrt(2)), line (R, 0) -> BS. Fig. 2b is R = L/2
//            (side L sqrt(2)/2, vertices at the edge midpoints).
//   spiral:  line BS -> origin (empty when the BS is at the origin), Archimedean
//            spiral r = R theta / (2 pi), theta in [0, 2 pi], then the straight line
//            (R, 0) -> BS. Fig. 2c is R = L/6, i.e. r = L theta / (12 pi).
//   hover:   every waypoint above the BS (size ignored).
// R is limited to L/2 so every shape stays inside the area (C6). Waypoints are
// spaced at equal arc length (constant speed along the path), q[0] = q[N-1] = the
// point above the BS (C1), so the speed of each of the N-1 moving slots is at most
// path_length / ((N-1) delta_t).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "skyrelay/planner/plan.hpp"
#include "skyrelay/planner/schedule.hpp"

namespace skyrelay::planner {

enum class Shape { hover, circle, rhombus, spiral };

std::string to_string(Shape s);

/// Length of the closed path of `shape` with size R = size_m, from and back to start_xy_m.
double benchmark_path_length_m(Shape shape, double size_m, const Eigen::Vector2d& start_xy_m);

/// N = slots waypoints of the shape at altitude altitude_m, starting and ending above
/// start_xy_m (the BS), equally spaced along the path.
std::vector<Eigen::Vector3d> benchmark_trajectory(Shape shape, int slots, double size_m,
                                                  const Eigen::Vector2d& start_xy_m,
                                                  double altitude_m);

/// Largest size R in [0, L/2] for which the N-slot shape respects C2 (v <= v_max) and
/// C4 (energy <= B_c). The energy is eq. (14) with every slot's relay power at its
/// upper bound P_max (FDR), so it holds for any schedule; it exceeds the scheduled
/// energy by at most (1 + alpha) P_max N delta_t (< 1 J for the paper's values).
/// Returns a negative value if even R = 0 (hovering) does not fit.
double battery_exact_size_m(const Problem& problem, Shape shape, int slots);

/// The benchmark plan for a given N: the shape at battery_exact_size_m, the chosen
/// schedule (benchmark, or optimal = PA.2 by MILP), evaluated. Throws PlanError if
/// N slots do not fit the battery.
Plan benchmark_plan(const Problem& problem, Shape shape, int slots, ScheduleKind schedule,
                    const MilpOptions& milp = {0.1, 1e-3});

}  // namespace skyrelay::planner
