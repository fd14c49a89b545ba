#pragma once
// The engines of a FlightSession: a FlightEngine whose plan grows one slot at a time.

#include <Eigen/Core>
#include <memory>

#include "skyrelay/cosim/flight.hpp"

namespace skyrelay::cosim::detail {

class SessionEngine : public FlightEngine {
 public:
  /// The plan got slot n = plan.position_m.size() - 1 (waypoint and GN): fly it from now on,
  /// from the previous waypoint (the start for n = 0). duration_s() is then its end.
  virtual void begin_slot() = 0;
};

/// physics.engine of the scenario flying `plan` (which outlives the engine) from rest at
/// `start_world_m`. Throws scenarios::ScenarioError for an unknown engine.
std::unique_ptr<SessionEngine> make_session_engine(const scenarios::Scenario& s,
                                                   const planner::Plan& plan,
                                                   const Eigen::Vector3d& start_world_m);

}  // namespace skyrelay::cosim::detail
