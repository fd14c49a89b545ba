#pragma once
// The plan made flyable: a smooth position reference through the planner's slot waypoints.

#include <Eigen/Core>
#include <vector>

namespace skyrelay::physics {

/// Reference at one instant, world frame.
struct ReferenceSample {
  Eigen::Vector3d p_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_world_mps2 = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;  ///< always 0: the payload's pointing is not modelled
};

/// Timing: waypoint q[n] is planned at t_n = n * slot_s (n = 0..N-1). The flight is a closed
/// loop from q[0] back to q[0] (the paper's C1): if q[N-1] != q[0] a closing waypoint q[0] is
/// appended at t_N = N * slot_s; otherwise the last waypoint is the end. The vehicle starts and
/// ends at rest.
///
/// Smoothing: a cubic spline through the waypoints, per axis on shared knot times, with zero
/// velocity *and* zero acceleration at both ends, so that the reference is C2 also where it
/// joins the hold before and after the flight (no step in commanded attitude at take-off). A
/// clamped cubic spline fixes only the end velocities; the two extra conditions are met by one
/// free knot inserted in the middle of the first and of the last segment, whose positions are
/// solved for (superposition of three tridiagonal solves and a 2x2 system). The spline's
/// acceleration is linear on each segment, so its largest norm is at a knot and is checked
/// exactly.
///
/// Timing: the first and last segment (leaving and reaching rest) take the time a smooth start
/// or stop at half the limit needs; every other segment keeps the plan's slot_s, and is paced
/// the same way only where the spline as timed exceeds twice the limit (a smaller excess is
/// left to the stretching below).
///
/// Acceleration limit: where a knot exceeds max_accel_mps2 the segments next to it are stretched
/// (a local time scaling: accelerations there fall roughly as the square of the stretch) and the
/// spline is rebuilt; if that has not converged after a fixed number of rounds, the whole
/// timeline is stretched uniformly by the remaining factor, which scales every acceleration by
/// 1/factor^2 and so meets the limit. The vehicle then passes q[n] at waypoint_times_s()[n] >= t_n
/// (physics reports when it actually got there instead of flying the plan's impossible corners);
/// waypoints are always hit exactly at those times.
///
/// Before 0 and after duration_s() the reference holds q[0] at rest. All waypoints equal (a
/// hover plan) gives exactly zero velocity and acceleration and exactly q[0].
class Reference {
 public:
  /// Throws std::invalid_argument for no waypoints, slot_s <= 0 or max_accel_mps2 <= 0.
  Reference(std::vector<Eigen::Vector3d> waypoints_world_m, double slot_s, double max_accel_mps2);

  /// Hover at p for duration_s, rounded up to whole 1 s slots (at least one).
  static Reference hover(const Eigen::Vector3d& p_world_m, double duration_s);
  /// The same smoothing through waypoints that are not a loop: no closing waypoint is
  /// appended, and after duration_s() the reference holds the last waypoint at rest. Flights
  /// built one slot at a time (cosim::FlightSession) chain these rest-to-rest.
  static Reference open(std::vector<Eigen::Vector3d> waypoints_world_m, double slot_s,
                        double max_accel_mps2);

  /// The same smoothing, open, starting from a moving state instead of rest: the spline leaves
  /// start.p_world_m at time 0 with start's velocity and acceleration (C2 with the reference
  /// it replaces, in-flight re-planning: cosim's Bullet engine) and ends at rest at the last
  /// waypoint. The acceleration limit is kept where the stretching can reach it; the start
  /// knot's acceleration is given. Before time 0 it holds start.
  static Reference from_state(const ReferenceSample& start,
                              std::vector<Eigen::Vector3d> waypoints_world_m, double slot_s,
                              double max_accel_mps2);

  ReferenceSample sample(double t_s) const;

  /// End of the flight after time scaling [s].
  double duration_s() const { return knot_t_.back(); }
  /// Duration before time scaling, (number of waypoints incl. the closing one - 1) * slot_s.
  double planned_duration_s() const;
  /// When waypoint n (and the closing q[0], if appended, last) is reached after time scaling [s].
  /// Times are from the reference's own start.
  const std::vector<double>& waypoint_times_s() const { return waypoint_t_; }
  /// The waypoints, plus the closing q[0] if it was appended.
  const std::vector<Eigen::Vector3d>& waypoints_world_m() const { return waypoint_p_; }
  /// Largest acceleration norm of the spline [m/s^2] (<= the limit given).
  double peak_accel_mps2() const { return peak_accel_mps2_; }
  double slot_s() const { return slot_s_; }

 private:
  Reference(std::vector<Eigen::Vector3d> waypoints_world_m, double slot_s, double max_accel_mps2,
            bool closed, const ReferenceSample* start = nullptr);
  void build();  // knots and second derivatives for the current segment durations
  double peak_knot_accel(std::vector<double>& per_knot) const;

  double slot_s_;
  std::vector<Eigen::Vector3d> waypoint_p_;
  std::vector<double> waypoint_t_;
  std::vector<double> segment_s_;  // durations of the spline segments (waypoint segments split)
  std::vector<double> knot_t_;
  std::vector<Eigen::Vector3d> knot_p_;
  std::vector<Eigen::Vector3d> knot_a_;  // spline second derivatives at the knots
  double peak_accel_mps2_ = 0.0;
  // Start velocity and acceleration (from_state); zero for a start at rest.
  Eigen::Vector3d start_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_a_ = Eigen::Vector3d::Zero();
};

}  // namespace skyrelay::physics
