#include "skyrelay/cosim/flight.hpp"

#include <algorithm>
#include <cmath>

namespace skyrelay::cosim {

FlightSample KinematicFlight::sample_at(const planner::Plan& plan, double t_s,
                                        const Eigen::Vector3d* start_world_m) {
  FlightSample s;
  s.t_s = t_s;
  const auto n_count = static_cast<long>(plan.position_m.size());
  if (n_count == 0) {
    if (start_world_m) s.p_world_m = s.reference_p_world_m = *start_world_m;
    return s;
  }
  const long n = std::clamp(static_cast<long>(std::floor(t_s / plan.slot_s)), 0L, n_count - 1);
  const Eigen::Vector3d& from =
      n == 0 && start_world_m
          ? *start_world_m
          : plan.position_m[static_cast<std::size_t>(n == 0 ? n_count - 1 : n - 1)];
  const Eigen::Vector3d& to = plan.position_m[static_cast<std::size_t>(n)];
  const double frac = std::clamp(t_s / plan.slot_s - static_cast<double>(n), 0.0, 1.0);
  s.p_world_m = from + frac * (to - from);
  s.v_world_mps = (to - from) / plan.slot_s;
  s.reference_p_world_m = s.p_world_m;
  s.power_w = plan.slot_power_w[static_cast<std::size_t>(n)];
  return s;
}

KinematicFlight::KinematicFlight(const planner::Plan& plan, double step_s,
                                 std::optional<Eigen::Vector3d> start_world_m)
    : plan_(plan),
      step_s_(step_s),
      start_world_m_(std::move(start_world_m)),
      state_(sample_at(plan, 0.0, start_world_m_ ? &*start_world_m_ : nullptr)) {}

void KinematicFlight::step() {
  // Energy by the rectangle rule over the step: the slot power is constant within a
  // slot and the steps divide the slots, so the sum equals sum P_d[n] delta_t.
  const double energy_j = state_.energy_j + state_.power_w * step_s_;
  ++step_index_;
  const physics::FlightOutcome outcome = state_.outcome;
  state_ = sample_at(plan_, static_cast<double>(step_index_) * step_s_,
                     start_world_m_ ? &*start_world_m_ : nullptr);
  state_.energy_j = energy_j;
  state_.outcome = outcome;
}

void KinematicFlight::resample() {
  const FlightSample before = state_;
  state_ = sample_at(plan_, static_cast<double>(step_index_) * step_s_,
                     start_world_m_ ? &*start_world_m_ : nullptr);
  state_.energy_j = before.energy_j;
  state_.outcome = before.outcome;
  state_.outcome_time_s = before.outcome_time_s;
}

double KinematicFlight::duration_s() const {
  return static_cast<double>(plan_.position_m.size()) * plan_.slot_s;
}

void KinematicFlight::finish() {
  if (state_.outcome == physics::FlightOutcome::flying) {
    state_.outcome = physics::FlightOutcome::completed;
    state_.outcome_time_s = state_.t_s;
  }
}

int KinematicFlight::slot_at(double t_s) const {
  const auto n_count = static_cast<int>(plan_.position_m.size());
  return std::clamp(static_cast<int>(std::floor(t_s / plan_.slot_s)), 0, std::max(0, n_count - 1));
}

}  // namespace skyrelay::cosim
