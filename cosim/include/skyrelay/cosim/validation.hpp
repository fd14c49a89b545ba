#pragma once
// `skyrelay validate`: flies a canonical set of manoeuvres in the rigid-body physics (the
// scenario's physics.power, default bemt) and compares the electrical energy drawn with the
// paper's analytic power model (eqs. (14)-(20)), the kinematic model and Zeng et al.'s P(V);
// and sweeps steady level flight 0-20 m/s per vehicle against the same models.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "skyrelay/physics/simulator.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {

/// One manoeuvre: slot waypoints (closed loop) and the scenario it is flown with.
struct Manoeuvre {
  std::string name;
  std::string description;
  scenarios::Scenario scenario;            ///< payload, vehicle, physics settings
  std::vector<Eigen::Vector3d> q_world_m;  ///< slot waypoints, q[N-1] == q[0]
  double cruise_speed_mps = 0.0;           ///< > 0: slots at this constant speed are "cruise"
  /// Vertical manoeuvres: the slots [climb_begin_slot, climb_end_slot) run from rest before a
  /// climb of climb_height_m to rest after it (energy above level flight vs m g dh).
  double climb_height_m = 0.0;
  std::size_t climb_begin_slot = 0, climb_end_slot = 0;
};

struct ManoeuvreResult {
  std::string name, description;
  std::string power_source, vehicle;  ///< physics.power and the vehicle file flown
  double mass_kg = 0.0;               ///< frame + payload
  double wind_mps = 0.0;              ///< mean wind
  bool turbulence = false;
  int slots = 0;
  double planned_s = 0.0, flown_s = 0.0;
  double energy_physics_j = 0.0;
  double energy_paper_j = 0.0;      ///< sum of eq. (14) P_d[n] delta_t
  double energy_kinematic_j = 0.0;  ///< same with the kinematic thrust model
  /// Zeng's P(V) at each slot's average speed (the vehicle's Zeng parameters) + payload and
  /// navigation power. Zeng's model is level flight in still air: zeng_applies is false for
  /// vertical manoeuvres (the energy is still computed, at the slot's 3-D speed).
  double energy_zeng_j = 0.0;
  bool zeng_applies = true;
  double rel_error_paper = 0.0;      ///< (paper - physics) / physics
  double rel_error_kinematic = 0.0;  ///< (kinematic - physics) / physics
  double rel_error_zeng = 0.0;       ///< (zeng - physics) / physics
  double tracking_rms_m = 0.0;       ///< RMS of |p - p_ref| over the flight
  // Constant-speed slots only (cruise manoeuvres): physics vs paper over those slots.
  int cruise_slots = 0;
  double cruise_energy_physics_j = 0.0, cruise_energy_paper_j = 0.0;
  // Vertical manoeuvres: physics energy over the climb window and its length.
  double climb_height_m = 0.0, climb_energy_physics_j = 0.0, climb_window_s = 0.0;
  /// Rotors' shaft energy over the same window (bemt; from the logged trace, planned times).
  double climb_shaft_energy_j = 0.0;
  double mean_shaft_power_w = 0.0;  ///< over the flight (bemt; 0 for table_fit)
  bool battery_depleted = false;
  physics::FlightOutcome outcome = physics::FlightOutcome::flying;
  physics::CrashCause crash_cause = physics::CrashCause::none;
  std::vector<double> slot_energy_physics_j, slot_energy_paper_j, slot_energy_kinematic_j,
      slot_energy_zeng_j;
  std::vector<double> time_s;
  std::vector<Eigen::Vector3d> position_m, reference_position_m;
  std::vector<double> shaft_power_w;  ///< bemt: rotors' shaft power (empty for table_fit)
};

/// The canonical set, all flown with `base`'s physics (engine forced to bullet, uav.vehicle
/// reset to auto: each payload flies the paper's vehicle for it):
/// hover 60 s above the BS for RIS M = 1000 and FDR A_n = 12, 30 s for RIS M = 400 and 1600;
/// FDR hovering against mean winds of 0, 5, 10 and 15 m/s (30 s) and 15 m/s with Dryden
/// turbulence; straight-line cruise (out and back, ramps at 1.5 m/s^2) at 5, 10 and 15 m/s;
/// the paper's circle benchmark (BS -> right midpoint, circle counter-clockwise, back; stops at
/// the joints); a square with stops at the corners (4 m/s^2 ramps); a climb 100 m -> 150 m at
/// 2 m/s, a hold and the descent back (FDR).
std::vector<Manoeuvre> canonical_manoeuvres(const scenarios::Scenario& base);

/// Slot waypoints along a closed polyline (x, y at `altitude_m`) flown from rest at `accel_mps2`
/// up to `speed_mps`, stopping at every vertex index in `stops` (and at the end), sampled at
/// the end of every slot of `slot_s`.
std::vector<Eigen::Vector3d> waypoints_along(const std::vector<Eigen::Vector2d>& polyline,
                                             const std::vector<std::size_t>& stops,
                                             double speed_mps, double accel_mps2, double altitude_m,
                                             double slot_s);
/// The same along a 3-D polyline.
std::vector<Eigen::Vector3d> waypoints_along(const std::vector<Eigen::Vector3d>& polyline,
                                             const std::vector<std::size_t>& stops,
                                             double speed_mps, double accel_mps2, double slot_s);

ManoeuvreResult fly_manoeuvre(const Manoeuvre& m);
std::vector<ManoeuvreResult> validate(const std::vector<Manoeuvre>& set);

/// Steady level flight at speed V, flown as a position hold against a mean wind of V with no
/// turbulence (the same physics as flying at V through still air): hold_s of flight, averages
/// over the last average_s.
struct SpeedSweepOptions {
  std::vector<double> speeds_mps;  ///< empty: 0, 1, ..., 20 m/s
  double hold_s = 12.0;
  double average_s = 6.0;
  /// Multiplies the vehicle's parasite drag areas (bemt) or C_d (table_fit): the dissipation
  /// check of the tests.
  double drag_area_scale = 1.0;
};

struct SpeedSweep {
  std::string vehicle, power_source, payload;  ///< payload: e.g. "ris M = 1000"
  double mass_kg = 0.0, air_density_kgpm3 = 0.0, gravity_mps2 = 0.0;
  double rotor_disc_area_m2 = 0.0;  ///< one rotor, pi R^2 (bemt)
  std::vector<double> speed_mps;
  std::vector<double> power_physics_w;        ///< motors' electrical power (sum of four)
  std::vector<double> shaft_power_physics_w;  ///< rotors' shaft power (bemt; 0 for table_fit)
  /// paper eq. (17) at speed V with the wind term v_a = 0: the sweep is V through still air,
  /// which the paper prices through its speed weight S_w (eq. (20)).
  std::vector<double> power_paper_w;
  /// paper eq. (17) hovering (V = 0) in a wind v_a = V: the same physical situation priced
  /// through the wind-drag weight D_w (eq. (19)) instead.
  std::vector<double> power_paper_hover_wind_w;
  std::vector<double> power_zeng_w;       ///< Zeng's P(V), the vehicle's Zeng parameters
  std::vector<double> power_kinematic_w;  ///< motor fit at |m g - F_drag(V)| / g, a = 0
  /// Sum over rotors of T_i^1.5 / sqrt(2 rho A): ideal momentum-theory power in hover.
  std::vector<double> momentum_ideal_power_w;
  std::vector<double> pitch_deg;          ///< mean tilt over the averaging window
  std::vector<double> rotor_speed_radps;  ///< mean of the four rotor speeds (bemt)
  std::vector<int> crashed;               ///< 1 if the hold ended in a crash
  std::vector<std::string> outcome;       ///< "flying" (lasted the hold) or how it ended
};

/// The sweep scenario of a vehicle: zeng2019 at its file mass with no payload (two FDR
/// antennas of zero weight); mn505s with the RIS M = 1000; at4130 with the FDR A_n = 12; any
/// other vehicle with base's payload. uav.mass_kg is the vehicle file's mass.
scenarios::Scenario sweep_scenario(const scenarios::Scenario& base, const std::string& vehicle);
/// The vehicles `skyrelay validate` sweeps: base's uav.vehicle if it is not auto, else all.
std::vector<std::string> sweep_vehicles(const scenarios::Scenario& base);
SpeedSweep speed_sweep(const scenarios::Scenario& s, const SpeedSweepOptions& opt = {});

/// Static thrust -> electrical power of the four rotors (bemt model of s's vehicle, bus at the
/// pack's open-circuit voltage at 50 % charge) against the paper's Table I fit (uav.motor).
struct StaticPowerComparison {
  std::string vehicle, motor_fit;
  std::vector<double> weight_kg;        ///< total thrust / g
  std::vector<double> power_physics_w;  ///< 4 x static_operating_point electrical power
  std::vector<double> power_fit_w;      ///< eq. (17) at weight_kg
  std::vector<int> saturated;           ///< 1 if the motor cannot reach it (duty > 1)
};
StaticPowerComparison static_power_comparison(const scenarios::Scenario& s,
                                              const std::vector<double>& weight_kg);

/// Everything `skyrelay validate` computes.
struct ValidationReport {
  std::vector<ManoeuvreResult> manoeuvres;
  std::vector<SpeedSweep> sweeps;
  std::vector<StaticPowerComparison> statics;
};
/// `skyrelay validate [--set ...]`: the canonical manoeuvres over the embedded default scenario
/// with `overrides`, the speed sweep of every vehicle of sweep_vehicles(), and the static power
/// comparison of the paper's two vehicles (the only ones with a Table I fit). An override of
/// uav.vehicle selects the swept vehicle only and is not applied to the scenario: the default
/// payload need not be liftable by it (zeng2019 cannot carry the FDR). Throws
/// scenarios::ScenarioError.
ValidationReport run_validation(const std::vector<std::string>& overrides = {});
/// The text `skyrelay validate` prints: validation_table, then every sweep and comparison.
std::string validation_report_text(const ValidationReport& report);

/// The tables `skyrelay validate` prints.
std::string validation_table(const std::vector<ManoeuvreResult>& results);
std::string speed_sweep_table(const SpeedSweep& sweep);
std::string static_power_table(const StaticPowerComparison& c);

/// Writes validation.h5 atomically: a group per manoeuvre, /<vehicle>/speed_sweep/* per sweep
/// and /<vehicle>/static_power/* per comparison.
void write_validation_log(const std::filesystem::path& file,
                          const std::vector<ManoeuvreResult>& results,
                          const std::vector<SpeedSweep>& sweeps = {},
                          const std::vector<StaticPowerComparison>& statics = {});

}  // namespace skyrelay::cosim
