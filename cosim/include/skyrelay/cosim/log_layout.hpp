#pragma once
// The run log's layout, defined once: every dataset and attribute of OUT/run.h5 with its
// type, shape, units, description and when it is present. The writer (log.cpp), the replay,
// `skyrelay info`, the tests and, through the JSON export (`skyrelay info --layout`,
// committed as tools/run_log_layout.json), the Python tools all name entries from here.
//
// Conventions the log states in its root `conventions` attribute:
//   - arrays are row-major: a (T,3) series is T rows of x, y, z (MATLAB's h5read returns
//     the transpose, 3 x T; tools/matlab/read_run.m turns it back);
//   - positions are in the world frame: x, y on the ground, z up, metres;
//   - GN ids are 0-based row indices of /scenario/gn_position_m, -1 = idle (the datasets
//     holding ids carry `index_base` = 0 and `idle` = -1 attributes);
//   - every series of /sim and /radio has /sim/time_s as its dimension scale on dim 0.

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace skyrelay::cosim::run_log {

/// Bumped when an entry changes meaning, moves or is removed (adding one does not bump it).
inline constexpr int kLayoutVersion = 2;

enum class Type { f64, i32, i64, str };
std::string_view to_string(Type t);

/// When an entry is in a log. Every run log has the `always` entries.
enum class Presence {
  always,
  rigid_body,        ///< physics.engine: bullet (attitude, rates, motors)
  bemt,              ///< rigid body with physics.power: bemt (rotor speeds, battery state)
  battery_depleted,  ///< the battery emptied before the plan ended
  n_search,          ///< the planner searched over the slot count N
  outer_iterations,  ///< Algorithm 1 logged its outer iterations
  radio_v2,          ///< radio.attitude_aware or radio.channel != free_space
  replans,           ///< planner.replan_every_slots re-solved the plan in flight
};
std::string_view to_string(Presence p);

/// One dataset (name empty: `object` is its path) or one attribute (`name` on `object`).
/// shape: comma-separated dims, symbols for the log's sizes: T logged samples, N slots,
/// K ground nodes, C candidate slot counts, I outer iterations, R in-flight replans; empty for
/// a scalar.
struct Entry {
  std::string_view key;  ///< stable name for tools, e.g. "plan.position_m", "plan_attr.slots"
  std::string_view object;
  std::string_view name;
  Type type;
  std::string_view shape;
  std::string_view units;  ///< SI, "1" dimensionless, "" for text
  std::string_view description;
  Presence presence = Presence::always;
  /// Idle samples or slots have no value here: written as h5.hpp's kMissingValue with a
  /// `_FillValue` attribute (NaN in memory and from skyrelay's readers).
  bool missing_when_idle = false;

  bool is_attribute() const { return !name.empty(); }
  /// The dataset's path, or the path of the object an attribute is on.
  std::string path() const { return std::string(object); }
  /// Dataset path, or object + "@" + name for an attribute (for messages).
  std::string where() const;
};

// Root attributes.
namespace root_attr {
inline constexpr Entry skyrelay_version{"root_attr.skyrelay_version",
                                        "/",
                                        "skyrelay_version",
                                        Type::str,
                                        "",
                                        "",
                                        "version of skyrelay that wrote the log"};
inline constexpr Entry layout_version{
    "root_attr.layout_version",
    "/",
    "layout_version",
    Type::i64,
    "",
    "1",
    "version of this layout (bumped when an entry changes meaning, moves or goes)"};
inline constexpr Entry conventions{
    "root_attr.conventions",
    "/",
    "conventions",
    Type::str,
    "",
    "",
    "array order, frames and GN id conventions of this log, in words"};
inline constexpr Entry scenario{
    "root_attr.scenario", "/", "scenario", Type::str, "", "", "the fully resolved scenario, YAML"};
inline constexpr Entry seed{"root_attr.seed",
                            "/",
                            "seed",
                            Type::i64,
                            "",
                            "1",
                            "master seed of the run (a uint64 stored as int64)"};
inline constexpr Entry payload{"root_attr.payload", "/", "payload", Type::str, "", "", "ris | fdr"};
inline constexpr Entry engine{
    "root_attr.engine", "/", "engine", Type::str, "", "", "flight engine: bullet | kinematic"};
}  // namespace root_attr

namespace scenario {
inline constexpr Entry gn_position_m{"scenario.gn_position_m",
                                     "/scenario/gn_position_m",
                                     "",
                                     Type::f64,
                                     "K,3",
                                     "m",
                                     "ground node positions, world frame; row k is GN k"};
inline constexpr Entry bs_position_m{"scenario.bs_position_m",
                                     "/scenario/bs_position_m",
                                     "",
                                     Type::f64,
                                     "3",
                                     "m",
                                     "base station position, world frame"};
}  // namespace scenario
namespace scenario_attr {
inline constexpr Entry area_side_m{
    "scenario_attr.area_side_m", "/scenario", "area_side_m", Type::f64, "", "m",
    "side of the square area"};
inline constexpr Entry altitude_m{
    "scenario_attr.altitude_m", "/scenario", "altitude_m", Type::f64, "", "m", "flight altitude H"};
inline constexpr Entry payload{
    "scenario_attr.payload", "/scenario", "payload", Type::str, "", "", "ris | fdr"};
inline constexpr Entry payload_size{
    "scenario_attr.payload_size",  "/scenario", "payload_size", Type::i64, "", "1",
    "RIS elements or FDR antennas"};
}  // namespace scenario_attr

namespace plan {
inline constexpr Entry position_m{"plan.position_m",
                                  "/plan/position_m",
                                  "",
                                  Type::f64,
                                  "N,3",
                                  "m",
                                  "slot waypoints q[n], world frame"};
inline constexpr Entry served_gn{"plan.served_gn",
                                 "/plan/served_gn",
                                 "",
                                 Type::i32,
                                 "N",
                                 "1",
                                 "GN served in slot n (0-based row of gn_position_m), -1 = idle"};
inline constexpr Entry slot_power_w{"plan.slot_power_w",
                                    "/plan/slot_power_w",
                                    "",
                                    Type::f64,
                                    "N",
                                    "W",
                                    "propulsion power P_d[n] of the planner's power model"};
inline constexpr Entry slot_rate_bps{"plan.slot_rate_bps",
                                     "/plan/slot_rate_bps",
                                     "",
                                     Type::f64,
                                     "N",
                                     "bit/s",
                                     "served GN's planned rate, 0 = idle"};
inline constexpr Entry slot_speed_mps{
    "plan.slot_speed_mps",         "/plan/slot_speed_mps", "", Type::f64, "N", "m/s",
    "planned speed v[n] in slot n"};
inline constexpr Entry slot_relay_power_w{"plan.slot_relay_power_w",
                                          "/plan/slot_relay_power_w",
                                          "",
                                          Type::f64,
                                          "N",
                                          "W",
                                          "FDR transmit power P_u[n] (Remark 1), 0 for a RIS"};
inline constexpr Entry slot_snr_db{"plan.slot_snr_db",
                                   "/plan/slot_snr_db",
                                   "",
                                   Type::f64,
                                   "N",
                                   "dB",
                                   "served GN's planned SNR; missing when idle",
                                   Presence::always,
                                   true};
inline constexpr Entry gn_bits{"plan.gn_bits",
                               "/plan/gn_bits",
                               "",
                               Type::f64,
                               "K",
                               "bit",
                               "bits the plan delivers to each GN"};
inline constexpr Entry n_sweep_slots{"plan.n_sweep_slots",
                                     "/plan/n_sweep_slots",
                                     "",
                                     Type::i32,
                                     "C",
                                     "1",
                                     "slot counts N the planner tried",
                                     Presence::n_search};
inline constexpr Entry n_sweep_r_min_bits{
    "plan.n_sweep_r_min_bits",          "/plan/n_sweep_r_min_bits", "", Type::f64, "C", "bit",
    "best r_min found at each tried N", Presence::n_search};
inline constexpr Entry iterations_r_min_bits{
    "plan.iterations_r_min_bits",       "/plan/iterations_r_min_bits", "", Type::f64, "I", "bit",
    "r_min after each outer iteration", Presence::outer_iterations};
}  // namespace plan
namespace plan_attr {
inline constexpr Entry slots{"plan_attr.slots", "/plan", "slots", Type::i64, "", "1",
                             "slot count N"};
inline constexpr Entry slot_s{"plan_attr.slot_s",   "/plan", "slot_s", Type::f64, "", "s",
                              "slot length delta_t"};
inline constexpr Entry r_min_bits{"plan_attr.r_min_bits",
                                  "/plan",
                                  "r_min_bits",
                                  Type::f64,
                                  "",
                                  "bit",
                                  "planned minimum bits over the GNs"};
inline constexpr Entry energy_j{"plan_attr.energy_j",       "/plan", "energy_j", Type::f64, "", "J",
                                "planned propulsion energy"};
inline constexpr Entry algorithm{"plan_attr.algorithm", "/plan", "algorithm", Type::str, "", "",
                                 "planner.algorithm"};
inline constexpr Entry schedule{"plan_attr.schedule",  "/plan", "schedule", Type::str, "", "",
                                "schedule solver used"};
inline constexpr Entry schedule_status{
    "plan_attr.schedule_status",    "/plan", "schedule_status", Type::str, "", "",
    "outcome of the schedule solve"};
inline constexpr Entry schedule_bound_bits{"plan_attr.schedule_bound_bits",
                                           "/plan",
                                           "schedule_bound_bits",
                                           Type::f64,
                                           "",
                                           "bit",
                                           "upper bound on r_min from the schedule's relaxation"};
inline constexpr Entry schedule_gap{"plan_attr.schedule_gap",
                                    "/plan",
                                    "schedule_gap",
                                    Type::f64,
                                    "",
                                    "1",
                                    "relative gap of the schedule to its bound"};
inline constexpr Entry termination{
    "plan_attr.termination", "/plan", "termination", Type::str, "", "", "why the planner stopped"};
inline constexpr Entry iterations{
    "plan_attr.iterations",           "/plan", "iterations", Type::i64, "", "1",
    "outer iterations of the planner"};
inline constexpr Entry min_slots{"plan_attr.min_slots",
                                 "/plan",
                                 "min_slots",
                                 Type::i64,
                                 "",
                                 "1",
                                 "N_min: fewest slots that reach every GN and return"};
inline constexpr Entry max_slots{"plan_attr.max_slots",
                                 "/plan",
                                 "max_slots",
                                 Type::i64,
                                 "",
                                 "1",
                                 "N_max: most slots the battery allows"};
inline constexpr Entry wall_time_s{"plan_attr.wall_time_s",
                                   "/plan",
                                   "wall_time_s",
                                   Type::f64,
                                   "",
                                   "s",
                                   "wall time of planning (varies between runs)"};
}  // namespace plan_attr

// In-flight re-scheduling (planner.replan_every_slots): one row per replan, in flight order.
// With replans, /plan holds the plan as finally flown (after the last one).
namespace replans {
inline constexpr Entry first_slot{
    "replans.first_slot",
    "/plan/replans/first_slot",
    "",
    Type::i32,
    "R",
    "1",
    "first slot re-solved, n0; slots before it were flown as they were",
    Presence::replans};
inline constexpr Entry time_s{"replans.time_s",
                              "/plan/replans/time_s",
                              "",
                              Type::f64,
                              "R",
                              "s",
                              "simulated time when slot n0 began",
                              Presence::replans};
inline constexpr Entry delivered_bits{"replans.delivered_bits",
                                      "/plan/replans/delivered_bits",
                                      "",
                                      Type::f64,
                                      "R,K",
                                      "bit",
                                      "bits delivered to each GN in slots 0..n0-1 (flown)",
                                      Presence::replans};
inline constexpr Entry energy_left_j{"replans.energy_left_j",
                                     "/plan/replans/energy_left_j",
                                     "",
                                     Type::f64,
                                     "R",
                                     "J",
                                     "battery energy left when slot n0 began",
                                     Presence::replans};
inline constexpr Entry scale{"replans.scale",
                             "/plan/replans/scale",
                             "",
                             Type::f64,
                             "R",
                             "1",
                             "scale of the remaining waypoints about the point above the BS "
                             "(1: unchanged, 0: all above the BS)",
                             Presence::replans};
inline constexpr Entry r_min_bits{"replans.r_min_bits",
                                  "/plan/replans/r_min_bits",
                                  "",
                                  Type::f64,
                                  "R",
                                  "bit",
                                  "planned r_min after the replan: delivered bits plus the bits "
                                  "planned in slots n0..N-1, minimum over the GNs",
                                  Presence::replans};
inline constexpr Entry stale_r_min_bits{"replans.stale_r_min_bits",
                                        "/plan/replans/stale_r_min_bits",
                                        "",
                                        Type::f64,
                                        "R",
                                        "bit",
                                        "the same with the plan before the replan",
                                        Presence::replans};
inline constexpr Entry remaining_energy_j{"replans.remaining_energy_j",
                                          "/plan/replans/remaining_energy_j",
                                          "",
                                          Type::f64,
                                          "R",
                                          "J",
                                          "planned energy of slots n0..N-1 after the replan",
                                          Presence::replans};
inline constexpr Entry served_gn{"replans.served_gn",
                                 "/plan/replans/served_gn",
                                 "",
                                 Type::i32,
                                 "R,N",
                                 "1",
                                 "the whole schedule after each replan (GN id, -1 = idle)",
                                 Presence::replans};
}  // namespace replans
namespace replans_attr {
inline constexpr Entry every_slots{
    "replans_attr.every_slots",   "/plan/replans",  "every_slots", Type::i64, "", "1",
    "planner.replan_every_slots", Presence::replans};
inline constexpr Entry initial_r_min_bits{"replans_attr.initial_r_min_bits",
                                          "/plan/replans",
                                          "initial_r_min_bits",
                                          Type::f64,
                                          "",
                                          "bit",
                                          "the planner's r_min before any replan",
                                          Presence::replans};
inline constexpr Entry initial_energy_j{"replans_attr.initial_energy_j",
                                        "/plan/replans",
                                        "initial_energy_j",
                                        Type::f64,
                                        "",
                                        "J",
                                        "the planner's energy before any replan",
                                        Presence::replans};
}  // namespace replans_attr

namespace sim {
inline constexpr Entry time_s{"sim.time_s",
                              "/sim/time_s",
                              "",
                              Type::f64,
                              "T",
                              "s",
                              "flight time of each logged sample; the dimension scale of every "
                              "series in /sim and /radio"};
inline constexpr Entry position_m{
    "sim.position_m", "/sim/position_m", "", Type::f64, "T,3", "m", "flown position, world frame"};
inline constexpr Entry velocity_mps{
    "sim.velocity_mps",           "/sim/velocity_mps", "", Type::f64, "T,3", "m/s",
    "flown velocity, world frame"};
inline constexpr Entry reference_position_m{"sim.reference_position_m",
                                            "/sim/reference_position_m",
                                            "",
                                            Type::f64,
                                            "T,3",
                                            "m",
                                            "position the flight was commanded to, world frame"};
inline constexpr Entry power_w{"sim.power_w", "/sim/power_w",          "", Type::f64, "T",
                               "W",           "electrical power drawn"};
inline constexpr Entry energy_j{
    "sim.energy_j", "/sim/energy_j", "", Type::f64, "T", "J", "energy drawn since take-off"};
inline constexpr Entry attitude_wxyz{"sim.attitude_wxyz",
                                     "/sim/attitude_wxyz",
                                     "",
                                     Type::f64,
                                     "T,4",
                                     "1",
                                     "attitude quaternion q_world_body (w, x, y, z)",
                                     Presence::rigid_body};
inline constexpr Entry body_rate_radps{
    "sim.body_rate_radps",          "/sim/body_rate_radps", "", Type::f64, "T,3", "rad/s",
    "angular velocity, body frame", Presence::rigid_body};
inline constexpr Entry motor_thrust_n{
    "sim.motor_thrust_n",   "/sim/motor_thrust_n", "", Type::f64, "T,4", "N",
    "thrust of each rotor", Presence::rigid_body};
inline constexpr Entry motor_power_w{"sim.motor_power_w",
                                     "/sim/motor_power_w",
                                     "",
                                     Type::f64,
                                     "T,4",
                                     "W",
                                     "electrical power of each motor",
                                     Presence::rigid_body};
inline constexpr Entry rotor_speed_radps{"sim.rotor_speed_radps",
                                         "/sim/rotor_speed_radps",
                                         "",
                                         Type::f64,
                                         "T,4",
                                         "rad/s",
                                         "rotor speeds (BEMT rotors, motor state)",
                                         Presence::bemt};
inline constexpr Entry shaft_power_w{"sim.shaft_power_w",
                                     "/sim/shaft_power_w",
                                     "",
                                     Type::f64,
                                     "T",
                                     "W",
                                     "sum of the rotors' aerodynamic shaft powers",
                                     Presence::bemt};
inline constexpr Entry battery_voltage_v{"sim.battery_voltage_v",
                                         "/sim/battery_voltage_v",
                                         "",
                                         Type::f64,
                                         "T",
                                         "V",
                                         "battery pack terminal voltage",
                                         Presence::bemt};
inline constexpr Entry battery_current_a{"sim.battery_current_a",
                                         "/sim/battery_current_a",
                                         "",
                                         Type::f64,
                                         "T",
                                         "A",
                                         "battery pack current",
                                         Presence::bemt};
inline constexpr Entry state_of_charge{
    "sim.state_of_charge",     "/sim/state_of_charge", "", Type::f64, "T", "1",
    "battery state of charge", Presence::bemt};
}  // namespace sim
namespace sim_attr {
inline constexpr Entry outcome{"sim_attr.outcome",
                               "/sim",
                               "outcome",
                               Type::str,
                               "",
                               "",
                               "completed | battery_depleted | landed | crashed"};
inline constexpr Entry outcome_time_s{
    "sim_attr.outcome_time_s",   "/sim", "outcome_time_s", Type::f64, "", "s",
    "flight time of the outcome"};
inline constexpr Entry crash_cause{
    "sim_attr.crash_cause",          "/sim", "crash_cause", Type::str, "", "",
    "none unless the flight crashed"};
inline constexpr Entry failsafe_action{"sim_attr.failsafe_action",
                                       "/sim",
                                       "failsafe_action",
                                       Type::str,
                                       "",
                                       "",
                                       "physics.battery_failsafe: land | return | none"};
inline constexpr Entry failsafe_low_s{
    "sim_attr.failsafe_low_s",
    "/sim",
    "failsafe_low_s",
    Type::f64,
    "",
    "s",
    "when the battery failsafe's low level was reached, -1 if never"};
inline constexpr Entry failsafe_critical_s{
    "sim_attr.failsafe_critical_s",
    "/sim",
    "failsafe_critical_s",
    Type::f64,
    "",
    "s",
    "when the battery failsafe's critical level was reached, -1 if never"};
inline constexpr Entry failsafe_emergency_s{
    "sim_attr.failsafe_emergency_s",
    "/sim",
    "failsafe_emergency_s",
    Type::f64,
    "",
    "s",
    "when the battery failsafe's emergency level was reached, -1 if never"};
inline constexpr Entry power_source{
    "sim_attr.power_source",          "/sim", "power_source", Type::str, "", "",
    "physics.power: bemt | table_fit"};
inline constexpr Entry vehicle{"sim_attr.vehicle",         "/sim", "vehicle", Type::str, "", "",
                               "vehicle file flown (bemt)"};
inline constexpr Entry takeoff_landing_energy_j{
    "sim_attr.takeoff_landing_energy_j",
    "/sim",
    "takeoff_landing_energy_j",
    Type::f64,
    "",
    "J",
    "energy of the take-off climb and the landing descent"};
inline constexpr Entry engine{
    "sim_attr.engine", "/sim", "engine", Type::str, "", "", "flight engine: bullet | kinematic"};
inline constexpr Entry steps{"sim_attr.steps",     "/sim", "steps", Type::i64, "", "1",
                             "physics steps taken"};
inline constexpr Entry flight_time_s{
    "sim_attr.flight_time_s", "/sim", "flight_time_s", Type::f64, "", "s",
    "duration of the flight"};
inline constexpr Entry energy_j{"sim_attr.energy_j",         "/sim", "energy_j", Type::f64, "", "J",
                                "energy drawn by the flight"};
inline constexpr Entry battery_j{"sim_attr.battery_j", "/sim", "battery_j", Type::f64, "", "J",
                                 "battery energy"};
inline constexpr Entry battery_depleted_at_s{"sim_attr.battery_depleted_at_s",
                                             "/sim",
                                             "battery_depleted_at_s",
                                             Type::f64,
                                             "",
                                             "s",
                                             "flight time at which the battery emptied",
                                             Presence::battery_depleted};
}  // namespace sim_attr

namespace validation {
inline constexpr Entry slot_energy_sim_j{"validation.slot_energy_sim_j",
                                         "/validation/slot_energy_sim_j",
                                         "",
                                         Type::f64,
                                         "N",
                                         "J",
                                         "energy the flight drew while flying slot n"};
inline constexpr Entry slot_energy_model_j{"validation.slot_energy_model_j",
                                           "/validation/slot_energy_model_j",
                                           "",
                                           Type::f64,
                                           "N",
                                           "J",
                                           "planned P_d[n] delta_t of the planner's power model"};
}  // namespace validation
namespace validation_attr {
inline constexpr Entry energy_sim_j{
    "validation_attr.energy_sim_j", "/validation", "energy_sim_j", Type::f64, "", "J",
    "energy the flight drew"};
inline constexpr Entry energy_model_j{"validation_attr.energy_model_j",
                                      "/validation",
                                      "energy_model_j",
                                      Type::f64,
                                      "",
                                      "J",
                                      "energy the planner's power model predicted"};
inline constexpr Entry rel_error{
    "validation_attr.rel_error", "/validation", "rel_error", Type::f64, "", "1",
    "(sim - model) / model"};
inline constexpr Entry power_model{
    "validation_attr.power_model", "/validation", "power_model", Type::str, "", "",
    "planner.power_model"};
// The flown plan priced by every analytic model against what the flight drew in its slots.
inline constexpr Entry slot_energy_drawn_j{
    "validation_attr.slot_energy_drawn_j", "/validation", "slot_energy_drawn_j", Type::f64, "",
    "J", "energy the flight drew in its slots (take-off and landing excluded)"};
inline constexpr Entry energy_paper_j{
    "validation_attr.energy_paper_j", "/validation", "energy_paper_j", Type::f64, "", "J",
    "the flown plan priced by the paper's eqs. (17)-(20)"};
inline constexpr Entry rel_error_paper{
    "validation_attr.rel_error_paper", "/validation", "rel_error_paper", Type::f64, "", "1",
    "(slot_energy_drawn_j - energy_paper_j) / energy_paper_j"};
inline constexpr Entry energy_kinematic_j{
    "validation_attr.energy_kinematic_j", "/validation", "energy_kinematic_j", Type::f64, "", "J",
    "the flown plan priced by the kinematic model"};
inline constexpr Entry rel_error_kinematic{
    "validation_attr.rel_error_kinematic", "/validation", "rel_error_kinematic", Type::f64, "",
    "1", "(slot_energy_drawn_j - energy_kinematic_j) / energy_kinematic_j"};
inline constexpr Entry energy_zeng_j{
    "validation_attr.energy_zeng_j", "/validation", "energy_zeng_j", Type::f64, "", "J",
    "the flown plan priced by Zeng et al.'s P(V)"};
inline constexpr Entry rel_error_zeng{
    "validation_attr.rel_error_zeng", "/validation", "rel_error_zeng", Type::f64, "", "1",
    "(slot_energy_drawn_j - energy_zeng_j) / energy_zeng_j"};
inline constexpr Entry energy_physics_j{
    "validation_attr.energy_physics_j", "/validation", "energy_physics_j", Type::f64, "", "J",
    "the flown plan priced by the vehicle's own steady-flight power"};
inline constexpr Entry rel_error_physics{
    "validation_attr.rel_error_physics", "/validation", "rel_error_physics", Type::f64, "", "1",
    "(slot_energy_drawn_j - energy_physics_j) / energy_physics_j"};
}  // namespace validation_attr

namespace radio {
inline constexpr Entry served_gn{
    "radio.served_gn",
    "/radio/served_gn",
    "",
    Type::i32,
    "T",
    "1",
    "GN served at the sample (0-based row of gn_position_m), -1 = idle"};
inline constexpr Entry snr_db{"radio.snr_db",
                              "/radio/snr_db",
                              "",
                              Type::f64,
                              "T",
                              "dB",
                              "served GN's SNR; missing when idle",
                              Presence::always,
                              true};
inline constexpr Entry rate_bps{"radio.rate_bps",
                                "/radio/rate_bps",
                                "",
                                Type::f64,
                                "T",
                                "bit/s",
                                "served GN's rate, 0 below the SNR threshold or idle"};
inline constexpr Entry relay_power_w{"radio.relay_power_w",
                                     "/radio/relay_power_w",
                                     "",
                                     Type::f64,
                                     "T",
                                     "W",
                                     "FDR P_u at the flown distances, 0 for a RIS"};
inline constexpr Entry gn_bits{"radio.gn_bits",
                               "/radio/gn_bits",
                               "",
                               Type::f64,
                               "K",
                               "bit",
                               "bits delivered in the flight, integrated every physics step"};
inline constexpr Entry theta_in_rad{"radio.theta_in_rad",
                                    "/radio/theta_in_rad",
                                    "",
                                    Type::f64,
                                    "T",
                                    "rad",
                                    "GN seen from the panel normal (RIS, panel frame) or the "
                                    "antenna boresight (FDR); missing when idle",
                                    Presence::radio_v2,
                                    true};
inline constexpr Entry theta_out_rad{"radio.theta_out_rad",
                                     "/radio/theta_out_rad",
                                     "",
                                     Type::f64,
                                     "T",
                                     "rad",
                                     "BS seen from the panel normal (RIS, panel frame) or the "
                                     "antenna boresight (FDR); missing when idle",
                                     Presence::radio_v2,
                                     true};
inline constexpr Entry gain_in{
    "radio.gain_in",
    "/radio/gain_in",
    "",
    Type::f64,
    "T",
    "1",
    "pattern gain towards the GN: RIS cos^q(theta_in), FDR antenna gain; missing when idle",
    Presence::radio_v2,
    true};
inline constexpr Entry gain_out{"radio.gain_out",
                                "/radio/gain_out",
                                "",
                                Type::f64,
                                "T",
                                "1",
                                "pattern gain towards the BS: RIS cos^q(theta_out), FDR antenna "
                                "gain; missing when idle",
                                Presence::radio_v2,
                                true};
inline constexpr Entry array_factor{"radio.array_factor",
                                    "/radio/array_factor",
                                    "",
                                    Type::f64,
                                    "T",
                                    "1",
                                    "RIS |AF|^2 / M^2 of the phases aligned for the slot (1 = "
                                    "aligned; 1 for an FDR); missing when idle",
                                    Presence::radio_v2,
                                    true};
inline constexpr Entry hop1_gain{"radio.hop1_gain",
                                 "/radio/hop1_gain",
                                 "",
                                 Type::f64,
                                 "T",
                                 "1",
                                 "GN -> UAV channel power gain; missing when idle",
                                 Presence::radio_v2,
                                 true};
inline constexpr Entry hop2_gain{"radio.hop2_gain",
                                 "/radio/hop2_gain",
                                 "",
                                 Type::f64,
                                 "T",
                                 "1",
                                 "UAV -> BS channel power gain; missing when idle",
                                 Presence::radio_v2,
                                 true};
inline constexpr Entry slot_snr_planned_db{"radio.slot_snr_planned_db",
                                           "/radio/slot_snr_planned_db",
                                           "",
                                           Type::f64,
                                           "N",
                                           "dB",
                                           "served GN's SNR the plan priced; missing when idle",
                                           Presence::radio_v2,
                                           true};
inline constexpr Entry slot_snr_flown_db{
    "radio.slot_snr_flown_db",
    "/radio/slot_snr_flown_db",
    "",
    Type::f64,
    "N",
    "dB",
    "served GN's SNR averaged (linear) over the slot's flown steps; missing when idle",
    Presence::radio_v2,
    true};
inline constexpr Entry slot_bits_planned{
    "radio.slot_bits_planned",         "/radio/slot_bits_planned", "", Type::f64, "N", "bit",
    "bits the plan expects in slot n", Presence::radio_v2};
inline constexpr Entry slot_bits_flown{"radio.slot_bits_flown",
                                       "/radio/slot_bits_flown",
                                       "",
                                       Type::f64,
                                       "N",
                                       "bit",
                                       "bits delivered while flying slot n",
                                       Presence::radio_v2};
}  // namespace radio
namespace radio_attr {
inline constexpr Entry r_min_bits{
    "radio_attr.r_min_bits",          "/radio", "r_min_bits", Type::f64, "", "bit",
    "flown minimum bits over the GNs"};
inline constexpr Entry attitude_aware{"radio_attr.attitude_aware",
                                      "/radio",
                                      "attitude_aware",
                                      Type::i64,
                                      "",
                                      "1",
                                      "1 if the link used the flown attitude",
                                      Presence::radio_v2};
inline constexpr Entry channel{
    "radio_attr.channel", "/radio",          "channel", Type::str, "", "",
    "radio.channel",      Presence::radio_v2};
inline constexpr Entry phase_tracking{
    "radio_attr.phase_tracking", "/radio",          "phase_tracking", Type::str, "", "",
    "radio.phase_tracking",      Presence::radio_v2};
inline constexpr Entry channel_seed{"radio_attr.channel_seed",
                                    "/radio",
                                    "channel_seed",
                                    Type::i64,
                                    "",
                                    "1",
                                    "seed of the channel draws (a uint64 stored as int64)",
                                    Presence::radio_v2};
}  // namespace radio_attr

// Attributes of the datasets that hold GN ids.
namespace gn_id_attr {
inline constexpr Entry plan_index_base{"gn_id_attr.plan_index_base",
                                       "/plan/served_gn",
                                       "index_base",
                                       Type::i64,
                                       "",
                                       "1",
                                       "GN ids are 0-based rows of /scenario/gn_position_m"};
inline constexpr Entry plan_idle{
    "gn_id_attr.plan_idle", "/plan/served_gn", "idle", Type::i64, "", "1", "value of an idle slot"};
inline constexpr Entry radio_index_base{"gn_id_attr.radio_index_base",
                                        "/radio/served_gn",
                                        "index_base",
                                        Type::i64,
                                        "",
                                        "1",
                                        "GN ids are 0-based rows of /scenario/gn_position_m"};
inline constexpr Entry radio_idle{
    "gn_id_attr.radio_idle",  "/radio/served_gn", "idle", Type::i64, "", "1",
    "value of an idle sample"};
inline constexpr Entry replans_index_base{"gn_id_attr.replans_index_base",
                                          "/plan/replans/served_gn",
                                          "index_base",
                                          Type::i64,
                                          "",
                                          "1",
                                          "GN ids are 0-based rows of /scenario/gn_position_m",
                                          Presence::replans};
inline constexpr Entry replans_idle{
    "gn_id_attr.replans_idle", "/plan/replans/served_gn", "idle", Type::i64, "", "1",
    "value of an idle slot",   Presence::replans};
}  // namespace gn_id_attr

/// The dims of a shape, in order: "T,3" -> {"T", "3"}; "" (a scalar) -> {}.
std::vector<std::string_view> shape_dims(std::string_view shape);

/// Every entry, in writing order.
std::span<const Entry* const> entries();

/// The entry with this key; throws std::out_of_range if there is none.
const Entry& entry(std::string_view key);

/// The text of the root `conventions` attribute.
std::string_view conventions_text();

/// The layout as JSON: {"layout_version", "conventions", "sizes": {symbol: meaning},
/// "presence": {name: meaning}, "entries": [{key, path, attribute, type, shape, units,
/// description, presence}]}. tools/run_log_layout.json is this text.
std::string layout_json();

}  // namespace skyrelay::cosim::run_log
