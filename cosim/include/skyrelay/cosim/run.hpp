#pragma once
// `skyrelay run`: load scenario -> plan -> fly -> radio at every step -> log.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "skyrelay/common/cancel.hpp"
#include "skyrelay/physics/simulator.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {

/// Logged time series, decimated to physics.log_rate_hz (T samples each).
struct Trace {
  std::vector<double> time_s;
  std::vector<Eigen::Vector3d> position_m, velocity_mps, reference_position_m;
  std::vector<double> power_w, energy_j;
  std::vector<Eigen::Vector4d> attitude_wxyz;                        ///< rigid body only
  std::vector<Eigen::Vector3d> body_rate_radps;                      ///< rigid body only
  std::vector<std::array<double, 4>> motor_thrust_n, motor_power_w;  ///< rigid body only
  std::vector<int> served_gn;                                        ///< -1 when idle
  std::vector<double> snr_db;                                        ///< NaN when idle
  std::vector<double> rate_bps;
  std::vector<double> relay_power_w;
  // bemt physics only.
  std::vector<std::array<double, 4>> rotor_speed_radps;
  std::vector<double> shaft_power_w, battery_voltage_v, battery_current_a, state_of_charge;
  // Radio v2 only (radio.attitude_aware or a channel other than free space); NaN when idle.
  std::vector<double> theta_in_rad,
      theta_out_rad;                         ///< GN / BS from the panel normal (FDR: boresight)
  std::vector<double> gain_in, gain_out;     ///< pattern gains towards GN / BS, linear
  std::vector<double> array_factor;          ///< RIS |AF|^2 / M^2 (phase misalignment)
  std::vector<double> hop1_gain, hop2_gain;  ///< channel power gains of the two hops
};

/// One in-flight re-scheduling (planner.replan_every_slots, planner::replan): /plan/replans.
struct ReplanRecord {
  int first_slot = 0;               ///< n0: slots before it were flown
  double time_s = 0.0;              ///< simulated time when slot n0 began
  Eigen::VectorXd delivered_bits;   ///< per GN, flown in slots 0..n0-1 (K), bit
  double energy_left_j = 0.0;       ///< battery energy left then, J
  double scale = 1.0;               ///< pull of the rest toward the BS (1: none)
  double r_min_bits = 0.0;          ///< planned r_min after: delivered + planned rest
  double stale_r_min_bits = 0.0;    ///< the same with the schedule before
  double remaining_energy_j = 0.0;  ///< planned energy of slots n0..N-1 after, J
  std::vector<int> served_gn;       ///< the whole schedule after (N)
};

/// The flown plan priced by one analytic power model, against the energy the flight drew in
/// its slots (take-off and landing excluded): the physics-versus-model check of every run.
struct ModelEnergy {
  planner::PowerModelKind model = planner::PowerModelKind::paper;
  double energy_j = 0.0;  ///< sum P_d[n] delta_t of the flown plan (its last re-solve) under it
  double rel_error = 0.0;  ///< (drawn - energy_j) / energy_j
};

/// Everything one run produced; what the log holds.
struct RunRecord {
  std::string scenario_yaml;  ///< fully resolved
  std::uint64_t seed = 0;
  std::vector<Eigen::Vector3d> gn_world_m;
  Eigen::Vector3d bs_world_m = Eigen::Vector3d::Zero();
  double area_side_m = 0.0;
  double altitude_m = 0.0;
  int payload_size = 0;  ///< RIS elements or FDR antennas
  std::string payload;   ///< "ris" | "fdr"
  planner::Plan plan;
  std::string engine;       ///< flight engine name
  std::string power_model;  ///< planner.power_model the plan was priced with
  bool rigid_body = false;
  Trace trace;
  Eigen::VectorXd flown_gn_bits;  ///< bits delivered in the flight, integrated every step (K)
  double flown_r_min_bits = 0.0;
  std::vector<double> slot_energy_flown_j;  ///< energy drawn while flying each slot (N)
  double flown_energy_j = 0.0;
  double flight_time_s = 0.0;
  double battery_j = 0.0;  ///< nominal B_c
  /// What the pack delivers until its cut-off (physics model: at the hover load; else B_c), J.
  double usable_j = 0.0;
  double budget_j = 0.0;  ///< what the plan may use: usable less the reserve and take-off/landing
  double takeoff_landing_budget_j = 0.0;  ///< scenarios::takeoff_landing_energy_j
  double battery_depleted_at_s = -1.0;    ///< < 0 if the battery lasted
  /// completed, battery_depleted, landed (battery failsafe) or crashed (never flying once
  /// fly_plan returns).
  physics::FlightOutcome outcome = physics::FlightOutcome::flying;
  physics::CrashCause crash_cause = physics::CrashCause::none;
  double outcome_time_s = -1.0;
  /// Battery failsafe: physics.battery_failsafe, and when each level was reached (-1: not).
  std::string failsafe_action = "none";
  double failsafe_low_s = -1.0;
  double failsafe_critical_s = -1.0;
  double failsafe_emergency_s = -1.0;
  /// Energy of the take-off climb and the landing descent (mission.takeoff_landing), J.
  double takeoff_landing_energy_j = 0.0;
  std::string power_source;  ///< physics.power: bemt | table_fit
  std::string vehicle;       ///< the vehicle file flown (bemt)
  long steps = 0;
  double wall_time_plan_s = 0.0, wall_time_fly_s = 0.0;
  // Radio v2: set when radio.attitude_aware or radio.channel != free_space.
  bool radio_v2 = false;
  bool attitude_aware = false;
  std::string channel, phase_tracking;
  std::uint64_t channel_seed = 0;       ///< derive_seed(seed, 2), air_to_ground draws
  std::vector<double> slot_snr_flown;   ///< mean flown SNR of each slot, linear (N)
  std::vector<double> slot_bits_flown;  ///< bits delivered while flying slot n (N)
  // In-flight re-scheduling; `plan` is then the plan as finally flown (its last re-solve).
  int replan_every_slots = 0;         ///< planner.replan_every_slots (0: off)
  std::vector<ReplanRecord> replans;  ///< in flight order
  double initial_r_min_bits = 0.0;    ///< the planner's r_min before any replan
  double initial_energy_j = 0.0;      ///< the planner's energy before any replan, J
  /// Every analytic model (paper, kinematic, zeng, physics in that order) pricing the flown
  /// plan, against slot_energy_flown_j's sum.
  std::vector<ModelEnergy> model_energies;
  double slot_energy_drawn_j = 0.0;  ///< sum of slot_energy_flown_j
};

/// Fills r.model_energies and r.slot_energy_drawn_j: the flown plan (r.plan) priced by every
/// analytic model of planner::kPowerModelNames beside the energy r.slot_energy_flown_j drew
/// (the physics model's steady-flight table is built from s if problem has none). Every run and
/// every finished FlightSession calls it.
void price_by_every_model(const scenarios::Scenario& s, const planner::Problem& problem,
                          RunRecord& r);

/// Runs a scenario end to end. Throws planner::PlanError if it cannot be planned, Cancelled
/// when `cancel` returns true (polled by the planner and every simulated second of flight).
/// planner_threads: PlannerOptions::threads of the plan (0: every core); the record is the
/// same for any count.
RunRecord run(const scenarios::Scenario& scenario, const CancelCheck& cancel = {},
              const ProgressReport& progress = {}, int planner_threads = 0);

/// Whether fly_plan checks the plan against the vehicle's limits first (planner::check_plan).
/// `skip` is for flights that are not missions: the validation's manoeuvres (climbs, hops).
enum class PlanCheck { enforce, skip };

/// Flies a given plan (its positions, schedule and slot powers filled, e.g. by
/// planner::evaluate_plan) with the scenario's engine, radio every step. run() is
/// make_plan followed by this. With planner.replan_every_slots = M > 0, as slots M, 2M, ...
/// begin (n0 < N) the rest of the plan is re-solved by planner::replan from the bits delivered
/// so far and the energy left (uav.battery_wh less the energy drawn, and for the rigid body at
/// most its state of charge times uav.battery_wh), and flown from there on. With
/// PlanCheck::enforce (the default) a plan outside the vehicle's limits (planner::check_plan)
/// is refused first: scenarios::ScenarioError listing each violation's slot and margin.
RunRecord fly_plan(const scenarios::Scenario& scenario, planner::Plan plan,
                   const CancelCheck& cancel = {}, const ProgressReport& progress = {},
                   PlanCheck check = PlanCheck::enforce);

/// Largest coordinate a given plan's waypoint may have, m (the area side is at most 1e5 m).
inline constexpr double kMaxGivenWaypointAbsM = 1e6;

/// A plan of given waypoints (N x 3 row-major, m, world frame) and served GNs (N; -1 idle),
/// priced by planner::evaluate_plan: what Python's plan_from_arrays builds. Checked before any
/// work with the bounds a scenario has (scenarios::WorkLimits): 1 <= N <= kMaxSlots, K x N <=
/// kMaxLinkEvaluations, N slot_s / step_s <= kMaxPhysicsSteps, every coordinate finite within
/// +-kMaxGivenWaypointAbsM, every GN -1 or in [0, K). Throws std::invalid_argument naming the
/// first bad entry.
planner::Plan plan_from_arrays(const scenarios::Scenario& scenario,
                               std::span<const double> position_m,
                               std::span<const std::int32_t> served_gn);

/// Process exit code of a run's outcome: 0 completed, landed by the failsafe or battery
/// depleted on the ground (reported), 3 crashed (also: the cut-off stopped the motors in the air).
int exit_code(const RunRecord& r);

/// One-line-per-item human summary (what `skyrelay run` and `skyrelay info` print).
std::string summary_text(const RunRecord& r);
/// The same summary as a JSON object.
std::string summary_json(const RunRecord& r, const std::filesystem::path& log_path);

}  // namespace skyrelay::cosim
