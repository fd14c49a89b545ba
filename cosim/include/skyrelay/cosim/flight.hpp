#pragma once
// The "fly" stage: something that moves the UAV along a plan, one step at a time.
// Kinematic playback lives here; the rigid-body flight plugs in behind the same
// interface (see docs/ARCHITECTURE.md).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>

#include "skyrelay/physics/simulator.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {

/// The flown state at one instant (world frame, SI).
struct FlightSample {
  double t_s = 0.0;
  Eigen::Vector3d p_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference_p_world_m = Eigen::Vector3d::Zero();
  double power_w = 0.0;   ///< electrical power drawn at t_s
  double energy_j = 0.0;  ///< energy drawn since take-off
  // Rigid-body quantities; left at their defaults by engines without attitude.
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body_radps = Eigen::Vector3d::Zero();
  std::array<double, 4> motor_thrust_n{};
  std::array<double, 4> motor_power_w{};
  bool battery_depleted = false;
  double depleted_at_s = -1.0;  ///< when the battery emptied, -1 while it lasts
  // First-principles physics (physics.power: bemt); zero otherwise.
  std::array<double, 4> rotor_speed_radps{};
  double shaft_power_w = 0.0;      ///< sum of the rotors' aerodynamic shaft powers
  double battery_voltage_v = 0.0;  ///< pack terminal voltage
  double battery_current_a = 0.0;
  double state_of_charge = 1.0;
  physics::FlightOutcome outcome = physics::FlightOutcome::flying;
  physics::CrashCause crash_cause = physics::CrashCause::none;
  double outcome_time_s = -1.0;
  /// Battery failsafe events (rigid body): when each level was reached, -1 if not.
  double failsafe_low_s = -1.0;
  double failsafe_critical_s = -1.0;
  double failsafe_emergency_s = -1.0;
};

class FlightEngine {
 public:
  virtual ~FlightEngine() = default;
  /// Name stored in the log ("kinematic", ...).
  virtual const char* name() const = 0;
  /// True if the engine has attitude and motors (rigid body).
  virtual bool rigid_body() const = 0;
  /// Current state.
  virtual const FlightSample& state() const = 0;
  /// Advances by one step of step_s.
  virtual void step() = 0;
  /// When the flight ends (touch-down at the start point), s. The kinematic playback takes
  /// exactly N delta_t; a rigid body may take longer where the plan is not flyable as timed.
  virtual double duration_s() const = 0;
  /// The plan slot being flown at time t (whose GN is served then), in [0, N), or -1 during
  /// take-off and landing (mission.takeoff_landing), when no GN is served.
  virtual int slot_at(double t_s) const = 0;
  /// Electrical load outside the vehicle model from the next step on [W]: the FDR's transmit
  /// power (1 + alpha) P_u. Engines that price slots by the plan (kinematic) ignore it.
  virtual void set_external_power_w(double /*p_w*/) {}
  /// Called when the flight reached duration_s(): decides the outcome (completed, unless the
  /// flight ended otherwise before).
  virtual void finish() = 0;
  /// The plan's waypoints of slots first_slot..N-1 changed in flight (planner.replan_every_slots,
  /// called as slot first_slot begins): fly them from now on. duration_s() and slot_at() follow.
  /// Engines that read the plan as they fly (kinematic) need nothing.
  virtual void replan_from(int /*first_slot*/) {}
};

/// The engine that physics.engine names, flying `plan` (which must outlive it).
/// Throws scenarios::ScenarioError for an engine this build does not have.
std::unique_ptr<FlightEngine> make_flight_engine(const scenarios::Scenario& scenario,
                                                 const planner::Plan& plan);

/// Plays the plan back exactly: during slot n (t in [n dt, (n+1) dt)) the UAV moves
/// in a straight line at constant speed from q[n-1] to q[n] (q[-1] := q[N-1], closed
/// loop, or the start point if one is given), and draws the analytic slot power P_d[n] of
/// eq. (14).
class KinematicFlight final : public FlightEngine {
 public:
  KinematicFlight(const planner::Plan& plan, double step_s,
                  std::optional<Eigen::Vector3d> start_world_m = std::nullopt);
  const char* name() const override { return "kinematic"; }
  bool rigid_body() const override { return false; }
  const FlightSample& state() const override { return state_; }
  void step() override;
  double duration_s() const override;
  int slot_at(double t_s) const override;
  void finish() override;
  /// Reads the plan again at the current time, keeping the energy drawn and the outcome: for
  /// a plan that grows while it is flown (FlightSession appends a slot, then flies it).
  void resample();

  /// Position, velocity and power of the playback at time t (stateless). `start_world_m`:
  /// where slot 0 begins instead of q[N-1]; with an empty plan the UAV is there, at rest.
  static FlightSample sample_at(const planner::Plan& plan, double t_s,
                                const Eigen::Vector3d* start_world_m = nullptr);

 private:
  const planner::Plan& plan_;
  double step_s_;
  std::optional<Eigen::Vector3d> start_world_m_;
  long step_index_ = 0;
  FlightSample state_;
};

}  // namespace skyrelay::cosim
