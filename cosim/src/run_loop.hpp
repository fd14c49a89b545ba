#pragma once
// The body of a flight, shared by fly_plan() (a whole plan) and FlightSession (one slot at a
// time), so that both evaluate the radio and keep the books the same way.

#include <Eigen/Core>
#include <vector>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/cosim/flight.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/radio/oriented.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim::detail {

/// Steps per slot must be whole (the radio and the schedule switch at slot boundaries), and so
/// must physics steps per controller update. Throws scenarios::ScenarioError.
void check_steps_divide_slot(const scenarios::Scenario& s);

/// A record with what comes from the scenario and the plan filled in, before the flight.
RunRecord begin_record(const scenarios::Scenario& s, const planner::Problem& problem,
                       planner::Plan plan);

/// Every step: the radio for the GN of the slot being flown, from the flown position (or
/// pose, radio v2), bits integrated with the rectangle rule, the FDR's transmit power passed
/// to a rigid body, energy per slot, and the trace decimated to physics.log_rate_hz.
class RunLoop {
 public:
  /// `r` (from begin_record) holds the plan that `engine` flies; problem, r and engine outlive
  /// the loop.
  RunLoop(const scenarios::Scenario& s, const planner::Problem& problem, RunRecord& r,
          FlightEngine& engine);
  /// Sizes the per-slot columns to the plan again (FlightSession appended a slot).
  void slots_changed();
  /// One step. Returns false, doing nothing, once the flight has ended (battery, crash).
  bool step();
  /// Steps taken.
  long steps() const { return steps_; }
  /// Ends the flight: with `reached_end` (all of the engine's duration_s() flown) the engine
  /// decides the outcome; then the final state and the totals go into the record.
  void end(bool reached_end);

 private:
  const planner::Problem& problem_;
  RunRecord& r_;
  FlightEngine& engine_;
  radio::OrientedModel oriented_;
  double dt_;
  long decimation_;
  double relay_factor_;
  Rng channel_rng_;
  radio::HopGains hops_;
  int hops_slot_ = -1;
  std::vector<long> slot_steps_;
  long steps_ = 0;
};

}  // namespace skyrelay::cosim::detail
