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
//
// Tour (planner.init = tour, Algorithm 1's start when no benchmark shape reaches every
// GN): the UAV flies BS -> h_1 -> ... -> h_K -> BS and hovers at each GN's hover point
// h_k; see make_tour and tour_trajectory below.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "skyrelay/planner/plan.hpp"
#include "skyrelay/planner/schedule.hpp"

namespace skyrelay::planner {

enum class Shape { hover, circle, rhombus, spiral };

std::string to_string(Shape s);

/// Speed and acceleration limits of the flown slot waypoints (C2 and its acceleration analogue):
/// the planner keeps |q[n] - q[n-1]| <= v_max delta_t and |q[n+1] - 2 q[n] + q[n-1]| <=
/// a_max delta_t^2, so the flight's smooth reference passes every waypoint at its planned time
/// instead of stretching the timeline. An infinite a_max gives constant speed along the path.
struct FlightLimits {
  double max_speed_mps = 62.0 / 3.6;
  double max_accel_mps2 = 2.0;
  double slot_s = 1.0;  ///< delta_t (benchmark_trajectory)
};
/// The limits of a problem: v_max, uav.max_accel_mps2 and delta_t of its PowerParams.
FlightLimits flight_limits(const PowerParams& power);

/// A path (xy polyline, at least one point) flown from rest to rest in `moves` slots of slot_s:
/// moves + 1 points, the first and last at the path's ends. The speed along the path is the
/// time-optimal profile under |a_tangential| <= a_max / sqrt 2, v^2 kappa <= a_max / sqrt 2
/// (kappa: the turning angle at a vertex over the shorter adjacent segment, after the path is
/// resampled at <= 1 m, so a sharp corner is a near stop), 2 v sin(theta / 2) <= (a_max -
/// a_max / sqrt 2) delta_t at a vertex turned by theta (the step in velocity the polyline makes
/// there, so that every waypoint's second difference stays within a_max) and v <= v_cap, with v_cap
/// <= v_max chosen by bisection so that the flight takes exactly moves * slot_s. Empty if even
/// v_max takes longer. Tangential and normal limits of a_max / sqrt 2 keep the total <= a_max;
/// a straight path (no vertex turns) needs no normal part and is flown at |a_tangential| <= a_max.
std::vector<Eigen::Vector2d> retime_path(const std::vector<Eigen::Vector2d>& path_xy_m, int moves,
                                         double slot_s, const FlightLimits& limits);
/// Shortest rest-to-rest flight time of the path under the limits [s] (retime_path at v_max).
double min_flight_time_s(const std::vector<Eigen::Vector2d>& path_xy_m, const FlightLimits& limits);

/// Length of the closed path of `shape` with size R = size_m, from and back to start_xy_m.
double benchmark_path_length_m(Shape shape, double size_m, const Eigen::Vector2d& start_xy_m);

/// N = slots waypoints of the shape at altitude altitude_m, starting and ending above
/// start_xy_m (the BS) at rest, flown along the path by retime_path under `limits` (the
/// default, infinite acceleration, spaces them equally along the path). Empty if the path
/// cannot be flown in N - 1 moves.
std::vector<Eigen::Vector3d> benchmark_trajectory(Shape shape, int slots, double size_m,
                                                  const Eigen::Vector2d& start_xy_m,
                                                  double altitude_m,
                                                  const FlightLimits& limits = {1e300, 1e300, 1.0});

/// Largest size R in [0, L/2] for which the N-slot shape respects C2 (v <= v_max) and
/// C4 (energy <= B_c). The energy is that of planner.power_model (eq. (14) for `paper`,
/// the kinematic thrust for `kinematic`, Zeng's eq. (12) for `zeng`) with every slot's
/// relay power at its upper bound P_max (FDR), so it holds for any schedule; it exceeds
/// the scheduled energy by at most (1 + alpha) P_max N delta_t (< 1 J for the paper's
/// values).
/// Returns a negative value if even R = 0 (hovering) does not fit.
double battery_exact_size_m(const Problem& problem, Shape shape, int slots);

/// The benchmark plan for a given N: the shape at battery_exact_size_m, the chosen
/// schedule (benchmark, or optimal = PA.2 by MILP), evaluated. Throws PlanError if
/// N slots do not fit the battery.
Plan benchmark_plan(const Problem& problem, Shape shape, int slots, ScheduleKind schedule,
                    const MilpOptions& milp = {10.0, 1e-3, 20});

/// Where the tour stops and in which order. Computed once per problem.
struct Tour {
  /// Hover point of GN k (K entries, world frame, z = altitude_m): of 101 points equally
  /// spaced on the horizontal segment from the BS towards GN k (the part inside the area),
  /// the one with GN k's highest SNR, hence rate (FDR relay power by Remark 1); the point
  /// nearest the BS on ties.
  std::vector<Eigen::Vector3d> hover_m;
  std::vector<double> hover_rate_bps;  ///< GN k's rate at hover_m[k] (K); 0 if in outage there
  /// Reach point of GN k (K, world frame, z = altitude_m): of the same 101 points, the one
  /// nearest the BS where GN k's SNR is at least kTourReachMarginDb above the threshold
  /// (hover_m[k] if none is). A tour too long for N slots stops here instead, which keeps
  /// every GN served where shrinking the tour towards the BS would leave the far ones in outage.
  std::vector<Eigen::Vector3d> reach_m;
  /// Visiting order (K GN indices): nearest neighbour from the BS, then 2-opt on the closed
  /// path BS -> h_order[0] -> ... -> BS; deterministic (ties go to the lower index).
  std::vector<int> order;
  double length_m = 0.0;  ///< horizontal length of that closed path
};

/// SNR above the threshold [dB] that a tour's reach point keeps (Tour::reach_m).
inline constexpr double kTourReachMarginDb = 1.0;

/// The tour of the problem's GNs (independent of N).
Tour make_tour(const Problem& problem);

/// N waypoints flying a tour, and how it had to be adapted to N and the battery.
struct TourTrajectory {
  /// N waypoints, q[0] = q[N-1] = the point above the BS (C1), every one in the area (C6).
  /// Empty when not even hovering above the BS for N slots fits the battery.
  std::vector<Eigen::Vector3d> position_m;
  double speed_mps = 0.0;  ///< cruise speed v <= v_max (m/s) of the flying slots; 0 at scale 0
  /// Stops used: BS + scale (s_k - BS) with s_k = h_k + toward_reach (r_k - h_k) (h_k the
  /// hover point, r_k the reach point). The full tour (scale 1, toward_reach 0) if it fits N
  /// slots and the battery; else the stops move towards the reach points, the least that
  /// fits (toward_reach in (0, 1], to 1e-4); only if the reach points do not fit either does
  /// the tour shrink towards the BS, to the largest scale in [0, 1) that fits.
  double scale = 0.0;
  double toward_reach = 0.0;
  /// Per GN (K): waypoints at its stop allotted to it, the arrival waypoint included (it
  /// counts for the first GN of a shared stop).
  std::vector<int> hover_slots;
};

/// The tour flown in N = slots waypoints. Each leg between stops (hover points closer than
/// 1 m share a stop) is split into the fewest equal steps of at most v delta_t, so a
/// waypoint falls on every stop; the remaining slots hover at the stops, split among the
/// GNs so that the hover bits n_k R_k are max-min balanced (water-filling, ties to the
/// lower index). v is the largest speed <= v_max for which the trajectory's energy
/// (evaluate_plan with planner.power_model, plus (1 + alpha) P_max in every slot for the
/// FDR, so it holds for any schedule) fits the battery B_c; lower speeds need more flying
/// slots and leave fewer to hover. If no speed fits, the tour shrinks towards the BS.
TourTrajectory tour_trajectory(const Problem& problem, const Tour& tour, int slots);

/// The point at the flight altitude where hovering for the whole flight gives the largest
/// max-min rate, proportional to 1 / sum_k 1 / R_k(p) (0 where some GN is in outage): the best
/// of a 41 x 41 grid over the area and the BS, refined on a finer grid around it.
Eigen::Vector3d max_min_hover_point(const Problem& problem);

/// N waypoints that fly from the BS straight to point_m (rest to rest, under the limits), hover
/// there and fly back (C1), at the fastest speed whose energy fits the battery for any schedule
/// (as tour_trajectory); if the legs do not fit, the point moves towards the BS (the largest
/// fraction that fits, to 1e-4). Empty if not even hovering above the BS for N slots fits.
std::vector<Eigen::Vector3d> hover_point_trajectory(const Problem& problem,
                                                    const Eigen::Vector3d& point_m, int slots);

/// The tour plan for a given N: tour_trajectory with the chosen schedule (optimal = PA.2
/// by MILP), evaluated; summary.init = "tour". Throws PlanError if N slots do not fit the
/// battery even when hovering.
Plan tour_plan(const Problem& problem, const Tour& tour, int slots, ScheduleKind schedule,
               const MilpOptions& milp = {10.0, 1e-3, 20});
/// Same, computing the tour first.
Plan tour_plan(const Problem& problem, int slots, ScheduleKind schedule,
               const MilpOptions& milp = {10.0, 1e-3, 20});

}  // namespace skyrelay::planner
