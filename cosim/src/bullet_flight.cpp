// The rigid-body flight engine: physics::Simulator (Bullet) flying the plan.

#include <algorithm>
#include <cmath>

#include "session_engine.hpp"
#include "skyrelay/common/rng.hpp"
#include "skyrelay/cosim/flight.hpp"
#include "skyrelay/scenarios/physics_model.hpp"

namespace skyrelay::cosim {
namespace {

// Physics waypoint m is reached at t = m delta_t. Planner slot n runs from q[n-1] to q[n]
// (q[-1] = q[N-1], closed loop), so the waypoints are q[N-1], q[0], ..., q[N-1]: slot n is
// flown between waypoint n and n+1. With take-off and landing, a vertical climb from the pad
// (beside the BS) comes first and a descent to it last, one waypoint per slot at the climb
// speed; `first_slot_waypoint` is the index of the waypoint where slot 0 begins.
struct Waypoints {
  std::vector<Eigen::Vector3d> p_world_m;
  int first_slot_waypoint = 0;
};

Waypoints physics_waypoints(const scenarios::Scenario& s, const planner::Plan& plan) {
  Waypoints w;
  const Eigen::Vector3d start = plan.position_m.back();
  std::vector<Eigen::Vector3d> climb;
  if (s.mission.takeoff_landing) {
    // The pad at ground level; the body's centre rests half a frame height above it.
    const Eigen::Vector3d pad(start.x() + s.mission.pad_offset_m, start.y(),
                              0.5 * s.physics.frame_height_m);
    const double step_m = s.mission.climb_speed_mps * plan.slot_s;
    const int n = std::max(1, static_cast<int>(std::ceil((start.z() - pad.z()) / step_m)));
    for (int i = 0; i <= n; ++i) {
      const double f = static_cast<double>(i) / n;
      climb.emplace_back(pad.x(), pad.y(), pad.z() + f * (start.z() - pad.z()));
    }
    climb.push_back(start);  // hop from above the pad to the plan's start, one slot
  }
  w.p_world_m = climb;
  if (!climb.empty()) w.p_world_m.pop_back();  // the hop ends at the plan's first waypoint
  w.first_slot_waypoint = static_cast<int>(w.p_world_m.size());
  w.p_world_m.push_back(start);
  w.p_world_m.insert(w.p_world_m.end(), plan.position_m.begin(), plan.position_m.end());
  if (!climb.empty()) {
    // Back to the pad: the climb reversed (its last point is the pad, closing the loop).
    for (auto it = climb.rbegin() + 1; it != climb.rend(); ++it) w.p_world_m.push_back(*it);
  }
  return w;
}

// The vehicle state of a simulator, as a FlightSample.
void sample_from(const physics::VehicleState& v, FlightSample& out) {
  out.t_s = v.t_s;
  out.p_world_m = v.p_world_m;
  out.v_world_mps = v.v_world_mps;
  out.reference_p_world_m = v.p_ref_world_m;
  out.power_w = v.power_w;
  out.energy_j = v.energy_j;
  out.q_world_body = v.q_world_body;
  out.omega_body_radps = v.omega_body_radps;
  out.motor_thrust_n = v.motor_thrust_n;
  out.motor_power_w = v.motor_power_w;
  out.battery_depleted = v.battery_depleted;
  out.depleted_at_s = v.depletion_time_s;
  out.rotor_speed_radps = v.rotor_speed_radps;
  out.shaft_power_w = v.shaft_power_w;
  out.battery_voltage_v = v.battery_voltage_v;
  out.battery_current_a = v.battery_current_a;
  out.state_of_charge = v.state_of_charge;
  out.outcome = v.outcome;
  out.crash_cause = v.crash_cause;
  out.outcome_time_s = v.outcome_time_s;
  out.failsafe_low_s = v.failsafe_low_s;
  out.failsafe_critical_s = v.failsafe_critical_s;
  out.failsafe_emergency_s = v.failsafe_emergency_s;
}

class BulletFlight final : public FlightEngine {
 public:
  BulletFlight(const scenarios::Scenario& s, const planner::Plan& plan)
      : BulletFlight(s, plan, physics_waypoints(s, plan)) {}
  const char* name() const override { return "bullet"; }
  bool rigid_body() const override { return true; }
  const FlightSample& state() const override { return state_; }
  void step() override {
    sim_.step();
    update();
  }
  double duration_s() const override {
    // A failsafe (or a fall) flies on past the plan: until the simulator says it is over.
    if (sim_.state().failsafe_active || sim_.state().motors_off) return sim_.failsafe_until_s();
    return slot_start_s_.empty() ? sim_.reference().duration_s()
                                 : sim_.reference_start_s() + sim_.reference().duration_s();
  }
  int slot_at(double t_s) const override {
    int n = 0;
    if (slot_start_s_.empty()) {
      const std::vector<double>& t = sim_.reference().waypoint_times_s();
      const auto it = std::upper_bound(t.begin(), t.end(), t_s);
      n = static_cast<int>(it - t.begin()) - 1 - first_slot_waypoint_;
    } else {
      const auto it = std::upper_bound(slot_start_s_.begin(), slot_start_s_.end(), t_s);
      n = static_cast<int>(it - slot_start_s_.begin()) - 1;
    }
    if (takeoff_landing_ && (n < 0 || n >= n_slots_)) return -1;
    return std::clamp(n, 0, n_slots_ - 1);
  }
  void set_external_power_w(double p_w) override { sim_.set_external_power_w(p_w); }
  void finish() override {
    sim_.complete();
    update();
  }
  // From the reference's state now (position, velocity, acceleration), so the commanded
  // motion stays C2, through the new waypoints of slots n0..N-1 and any landing after them.
  void replan_from(int first_slot) override {
    if (slot_start_s_.empty()) {
      // Slot n starts at physics waypoint first + n (the flight's reference starts at 0).
      const std::vector<double>& t = sim_.reference().waypoint_times_s();
      slot_start_s_.assign(t.begin() + first_slot_waypoint_,
                           t.begin() + first_slot_waypoint_ + n_slots_ + 1);
    }
    const double t0 = state_.t_s;
    const physics::ReferenceSample now = sim_.reference().sample(t0 - sim_.reference_start_s());
    std::vector<Eigen::Vector3d> w(plan_.position_m.begin() + first_slot, plan_.position_m.end());
    w.insert(w.end(), landing_.begin(), landing_.end());
    physics::Reference ref =
        physics::Reference::from_state(now, std::move(w), plan_.slot_s, max_accel_mps2_);
    // Waypoint j of the new reference ends slot first_slot + j - 1.
    const std::vector<double>& t = ref.waypoint_times_s();
    for (int n = first_slot; n <= n_slots_; ++n) {
      slot_start_s_[static_cast<std::size_t>(n)] = t0 + t[static_cast<std::size_t>(n - first_slot)];
    }
    sim_.set_reference(std::move(ref), t0);
    update();
  }

 private:
  BulletFlight(const scenarios::Scenario& s, const planner::Plan& plan, Waypoints w)
      : BulletFlight(s, plan, std::move(w), scenarios::vehicle_model(s)) {}
  BulletFlight(const scenarios::Scenario& s, const planner::Plan& plan, Waypoints w,
               const physics::VehicleModel& vehicle)
      : plan_(plan),
        n_slots_(static_cast<int>(plan.position_m.size())),
        first_slot_waypoint_(w.first_slot_waypoint),
        takeoff_landing_(s.mission.takeoff_landing),
        max_accel_mps2_(s.physics.max_reference_accel_mps2),
        landing_(w.p_world_m.begin() + w.first_slot_waypoint + n_slots_ + 1, w.p_world_m.end()),
        sim_(vehicle, scenarios::controller_gains(s, vehicle), scenarios::wind_model(s),
             physics::Reference(std::move(w.p_world_m), plan.slot_s,
                                s.physics.max_reference_accel_mps2),
             derive_seed(s.seed, 1)) {
    update();
  }

  void update() { sample_from(sim_.state(), state_); }

  const planner::Plan& plan_;
  int n_slots_;
  int first_slot_waypoint_;
  bool takeoff_landing_;
  double max_accel_mps2_;
  std::vector<Eigen::Vector3d> landing_;  // physics waypoints after the plan's last
  physics::Simulator sim_;
  // Start of each slot and the end of the last (N + 1), once the flight was re-planned.
  std::vector<double> slot_start_s_;
  FlightSample state_;
};

// The rigid body flown one slot at a time: slot n is a rest-to-rest reference from the
// previous waypoint to q[n] (the next waypoint is not known yet), started when slot n - 1
// ended. A hover slot is exactly the hover of a whole plan.
class BulletSessionFlight final : public detail::SessionEngine {
 public:
  BulletSessionFlight(const scenarios::Scenario& s, const planner::Plan& plan,
                      const Eigen::Vector3d& start)
      : BulletSessionFlight(s, plan, start, scenarios::vehicle_model(s)) {}
  const char* name() const override { return "bullet"; }
  bool rigid_body() const override { return true; }
  const FlightSample& state() const override { return state_; }
  void step() override {
    sim_.step();
    sample_from(sim_.state(), state_);
  }
  double duration_s() const override {
    if (sim_.state().failsafe_active || sim_.state().motors_off) return sim_.failsafe_until_s();
    return end_s_;
  }
  int slot_at(double t_s) const override {
    const auto it = std::upper_bound(slot_start_s_.begin(), slot_start_s_.end(), t_s);
    const int n = static_cast<int>(it - slot_start_s_.begin()) - 1;
    return std::clamp(n, 0, std::max(0, static_cast<int>(slot_start_s_.size()) - 1));
  }
  void set_external_power_w(double p_w) override { sim_.set_external_power_w(p_w); }
  void finish() override {
    sim_.complete();
    sample_from(sim_.state(), state_);
  }
  void begin_slot() override {
    const std::size_t n = plan_.position_m.size() - 1;
    const Eigen::Vector3d& from = n == 0 ? start_ : plan_.position_m[n - 1];
    physics::Reference ref =
        physics::Reference::open({from, plan_.position_m[n]}, plan_.slot_s, max_accel_mps2_);
    const double t0 = sim_.state().t_s;
    end_s_ = t0 + ref.duration_s();
    sim_.set_reference(std::move(ref), t0);
    slot_start_s_.push_back(t0);
    sample_from(sim_.state(), state_);
  }

 private:
  BulletSessionFlight(const scenarios::Scenario& s, const planner::Plan& plan,
                      const Eigen::Vector3d& start, const physics::VehicleModel& vehicle)
      : plan_(plan),
        start_(start),
        max_accel_mps2_(s.physics.max_reference_accel_mps2),
        sim_(vehicle, scenarios::controller_gains(s, vehicle), scenarios::wind_model(s),
             physics::Reference::open({start}, plan.slot_s, s.physics.max_reference_accel_mps2),
             derive_seed(s.seed, 1)) {
    sample_from(sim_.state(), state_);
  }

  const planner::Plan& plan_;
  Eigen::Vector3d start_;
  double max_accel_mps2_;
  physics::Simulator sim_;
  std::vector<double> slot_start_s_;
  double end_s_ = 0.0;
  FlightSample state_;
};

// Kinematic playback of a growing plan: KinematicFlight from the start point, read again when
// a slot is appended.
class KinematicSessionFlight final : public detail::SessionEngine {
 public:
  KinematicSessionFlight(const planner::Plan& plan, double step_s, const Eigen::Vector3d& start)
      : flight_(plan, step_s, start) {}
  const char* name() const override { return flight_.name(); }
  bool rigid_body() const override { return false; }
  const FlightSample& state() const override { return flight_.state(); }
  void step() override { flight_.step(); }
  double duration_s() const override { return flight_.duration_s(); }
  int slot_at(double t_s) const override { return flight_.slot_at(t_s); }
  void finish() override { flight_.finish(); }
  void begin_slot() override { flight_.resample(); }

 private:
  KinematicFlight flight_;
};

}  // namespace

namespace detail {

std::unique_ptr<SessionEngine> make_session_engine(const scenarios::Scenario& s,
                                                   const planner::Plan& plan,
                                                   const Eigen::Vector3d& start_world_m) {
  switch (s.physics.engine) {
    case scenarios::Engine::kinematic:
      return std::make_unique<KinematicSessionFlight>(plan, s.physics.step_s, start_world_m);
    case scenarios::Engine::bullet:
      return std::make_unique<BulletSessionFlight>(s, plan, start_world_m);
  }
  throw std::invalid_argument("physics.engine: not in kEngineNames");
}

}  // namespace detail

std::unique_ptr<FlightEngine> make_flight_engine(const scenarios::Scenario& s,
                                                 const planner::Plan& plan) {
  switch (s.physics.engine) {
    case scenarios::Engine::kinematic:
      return std::make_unique<KinematicFlight>(plan, s.physics.step_s);
    case scenarios::Engine::bullet:
      return std::make_unique<BulletFlight>(s, plan);
  }
  throw std::invalid_argument("physics.engine: not in kEngineNames");
}

}  // namespace skyrelay::cosim
