#pragma once
// `skyrelay validate`: flies a canonical set of manoeuvres in the rigid-body physics and
// compares the electrical energy its motors draw with the paper's analytic power model
// (eqs. (14)-(20)) and with the kinematic model (planner::PowerModelKind::kinematic).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {

/// One manoeuvre: slot waypoints (closed loop) and the scenario it is flown with.
struct Manoeuvre {
  std::string name;
  std::string description;
  scenarios::Scenario scenario;            ///< payload, vehicle, physics settings
  std::vector<Eigen::Vector3d> q_world_m;  ///< slot waypoints, q[N-1] == q[0]
  double cruise_speed_mps = 0.0;           ///< > 0: slots at this constant speed are "cruise"
};

struct ManoeuvreResult {
  std::string name, description;
  int slots = 0;
  double planned_s = 0.0, flown_s = 0.0;
  double energy_physics_j = 0.0;
  double energy_paper_j = 0.0;       ///< sum of eq. (14) P_d[n] delta_t
  double energy_kinematic_j = 0.0;   ///< same with the kinematic thrust model
  double rel_error_paper = 0.0;      ///< (paper - physics) / physics
  double rel_error_kinematic = 0.0;  ///< (kinematic - physics) / physics
  double tracking_rms_m = 0.0;       ///< RMS of |p - p_ref| over the flight
  // Constant-speed slots only (cruise manoeuvres): physics vs paper over those slots.
  int cruise_slots = 0;
  double cruise_energy_physics_j = 0.0, cruise_energy_paper_j = 0.0;
  bool battery_depleted = false;
  std::vector<double> slot_energy_physics_j, slot_energy_paper_j, slot_energy_kinematic_j;
  std::vector<double> time_s;
  std::vector<Eigen::Vector3d> position_m, reference_position_m;
};

/// The canonical set: 60 s hover at the BS for RIS M = 1000 and FDR A_n = 12; straight-line
/// cruise (out and back, ramps at 1.5 m/s^2) at 5, 10 and 15 m/s; the paper's circle benchmark
/// (BS -> right midpoint, circle counter-clockwise, back; stops at the joints); a square with
/// stops at the corners (4 m/s^2 ramps). `base` supplies everything else (the engine is forced
/// to bullet).
std::vector<Manoeuvre> canonical_manoeuvres(const scenarios::Scenario& base);

/// Slot waypoints along a closed polyline (x, y at `altitude_m`) flown from rest at `accel_mps2`
/// up to `speed_mps`, stopping at every vertex index in `stops` (and at the end), sampled at
/// the end of every slot of `slot_s`.
std::vector<Eigen::Vector3d> waypoints_along(const std::vector<Eigen::Vector2d>& polyline,
                                             const std::vector<std::size_t>& stops,
                                             double speed_mps, double accel_mps2, double altitude_m,
                                             double slot_s);

ManoeuvreResult fly_manoeuvre(const Manoeuvre& m);
std::vector<ManoeuvreResult> validate(const std::vector<Manoeuvre>& set);

/// The table `skyrelay validate` prints.
std::string validation_table(const std::vector<ManoeuvreResult>& results);
/// Writes validation.h5 (a group per manoeuvre) atomically.
void write_validation_log(const std::filesystem::path& file,
                          const std::vector<ManoeuvreResult>& results);

}  // namespace skyrelay::cosim
