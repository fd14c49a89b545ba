#pragma once
// A flight decided one slot at a time: the caller picks each slot's waypoint and served GN
// after seeing the state the previous slot left (what the Python environment
// skyrelay.env.RelayEnv steps). It flies with the same engines, the same radio evaluation at
// every physics step and the same bookkeeping as run() (one loop body: cosim/src/run_loop.hpp),
// and finish() returns a RunRecord that write_run_log() writes like any run.
//
// The flight starts at rest at `start_world_m` (default: above the base station at
// uav.altitude_m, where the hover plan flies). Slot n goes from the previous waypoint (the
// start for n = 0) to q[n] while GN a[n] is served:
//  - physics.engine kinematic: a straight line in exactly planner.slot_s, drawing the analytic
//    slot power (planner::slot_power_w at the slot's speed with the FDR relay power of the
//    planned link). Playback has no battery, so the session ends the flight (battery_depleted)
//    at the step where the energy drawn reaches uav.battery_wh.
//  - bullet: a rest-to-rest reference from the previous waypoint to q[n]
//    (physics::Reference::open), since the next waypoint is not known yet: the vehicle stops at
//    every waypoint, and a move that is not flyable in slot_s within
//    physics.max_reference_accel_mps2 takes longer (the slot lasts until the reference ends).
//    A slot that does not move is an exact hover, so a hover plan flown slot by slot gives the
//    same log as run() bit for bit.
// mission.takeoff_landing is refused (the session starts in the air), and so is
// planner.replan_every_slots (the caller decides every slot).

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "skyrelay/common/cancel.hpp"
#include "skyrelay/cosim/flight.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {

class FlightSession {
 public:
  /// Throws scenarios::ScenarioError for a scenario the session cannot fly.
  explicit FlightSession(const scenarios::Scenario& scenario,
                         std::optional<Eigen::Vector3d> start_world_m = std::nullopt);
  ~FlightSession();
  FlightSession(FlightSession&&) noexcept;
  FlightSession& operator=(FlightSession&&) noexcept;

  /// Flies the next slot to waypoint q_world_m serving GN `served_gn` (-1: idle). Returns
  /// false, flying nothing, once the flight has ended (battery, crash) or after finish().
  /// Throws std::invalid_argument for a GN out of [-1, K) or a non-finite waypoint, Cancelled
  /// when `cancel` returns true (polled every simulated second).
  bool fly_slot(const Eigen::Vector3d& q_world_m, int served_gn, const CancelCheck& cancel = {});

  int slots() const;  ///< slots flown so far
  /// The flight has ended: battery depleted or crashed (FlightSample::outcome), or finished.
  bool ended() const;
  /// The vehicle now. Its outcome is the engine's: outcome() also knows the playback's battery.
  const FlightSample& state() const;
  /// flying; battery_depleted or crashed once the flight ended; completed after finish().
  physics::FlightOutcome outcome() const;
  const Eigen::VectorXd& gn_bits() const;  ///< bits delivered so far, per GN (K)
  const Eigen::Vector3d& start_world_m() const;
  const planner::Problem& problem() const;
  /// Everything so far: the plan of the slots flown (planned columns as evaluate_plan fills
  /// them), the trace, delivered bits; totals are final only after finish().
  const RunRecord& record() const;
  /// Ends the flight (completed, unless it ended before) and returns the record. Once.
  RunRecord finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skyrelay::cosim
