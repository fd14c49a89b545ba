#pragma once
// A scenario: every parameter of a run, resolved (defaults applied, overrides
// applied, GN positions placed). Field names mirror the YAML keys one to one
// (`uav.max_speed_kmh` is `uav.max_speed_kmh`), units in the names as in the file.
// Conversion to the SI model structs of radio/ and planner/ is in model.hpp.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "skyrelay/common/names.hpp"
#include "skyrelay/common/thrust_power_fit.hpp"
#include "skyrelay/physics/failsafe.hpp"
#include "skyrelay/physics/power_source.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/radio/oriented.hpp"
#include "skyrelay/render/geometry.hpp"
#include "skyrelay/render/output.hpp"

namespace skyrelay::scenarios {

enum class PayloadType { ris, fdr };
/// physics.power: first-principles rotors, motors and battery, or the paper's Table I fit.
using PowerSource = physics::PowerSource;
/// physics.gains: derived from the vehicle's rotor dynamics, or the physics.gain_* keys.
enum class GainsMode { automatic, manual };
/// physics.engine: kinematic playback of the plan, or Bullet rigid-body dynamics.
enum class Engine { kinematic, bullet };

/// The one name table of each choice defined here; the other choices' tables live beside
/// their enums (planner::kAlgorithmNames, radio::kChannelNames, render::kCameraNames, ...).
inline constexpr NameTable<PayloadType, 2> kPayloadTypeNames{
    {{"ris", PayloadType::ris}, {"fdr", PayloadType::fdr}}};
inline constexpr NameTable<GainsMode, 2> kGainsModeNames{
    {{"auto", GainsMode::automatic}, {"manual", GainsMode::manual}}};
inline constexpr NameTable<Engine, 2> kEngineNames{
    {{"kinematic", Engine::kinematic}, {"bullet", Engine::bullet}}};
/// profile: the defaults a scenario starts from. `vehicle`: the vehicle that flies (its own
/// power, first-principles physics, an energy reserve, dynamics limits). `paper`: every
/// assumption of the paper (profile_defaults in model.hpp lists them); keys a file or --set
/// gives still override either.
enum class Profile { vehicle, paper };
inline constexpr NameTable<Profile, 2> kProfileNames{
    {{"vehicle", Profile::vehicle}, {"paper", Profile::paper}}};

/// Motor fit of eq. (17), P_th = c1 W^2 + c2 W + c3 with W in kg (common/thrust_power_fit.hpp).
using MotorSpec = ThrustPowerFit;

struct Scenario {
  Profile profile = Profile::vehicle;  ///< the defaults the other keys start from
  std::uint64_t seed = 1;

  struct Area {
    double side_m = 750.0;  ///< L; the area is [-L/2, L/2]^2 centred on the origin
  } area;

  struct GroundNodes {
    int count = 10;                            ///< K
    std::vector<Eigen::Vector2d> positions_m;  ///< resolved: explicit or placed from `seed`
    double height_m = 0.0;                     ///< GN antenna height (paper: 0)
    bool positions_explicit = false;           ///< true if the file listed them
  } ground_nodes;

  struct BaseStation {
    Eigen::Vector3d position_m{0.0, 0.0, 15.0};  ///< l_BS = [0, 0, H_BS]
  } base_station;

  struct Uav {
    double altitude_m = 100.0;        ///< H_u
    double mass_kg = 3.25;            ///< U_w: frame *with* battery
    double battery_weight_kg = 1.35;  ///< B_w: informational, part of mass_kg
    double max_speed_kmh = 62.0;      ///< v_max
    /// a_max of the planned slot waypoints (every plan's second differences stay within
    /// a_max delta_t^2); at most physics.max_reference_accel_mps2. Half of the reference's
    /// 4 m/s^2 by default: a cubic spline through waypoints whose second differences sit at
    /// the limit overshoots it (up to 3x where they alternate), and the reference would then
    /// stretch the timeline. Infinite (`none` in a file): no limit, the paper's planner.
    double max_accel_mps2 = 2.0;
    double max_thrust_kg = 17.0;  ///< T_max
    double battery_wh = 45.0;     ///< B_c
    MotorSpec motor;              ///< resolved: `auto` picks the paper's motor for the payload
    bool motor_auto = true;
    double drag_coefficient = 0.005;  ///< C_d
    double frame_area_m2 = 0.25;      ///< A_UAV (0.5 m x 0.5 m)
    double navigation_power_w = 0.0;  ///< P_tr
    /// Vehicle file (physics/vehicles) for the bemt physics; "auto": mn505s for the RIS,
    /// at4130 for the FDR (the paper's motors).
    std::string vehicle = "auto";
  } uav;

  struct Environment {
    double air_density_kgpm3 = 1.225;  ///< rho_a
    double wind_speed_mps = 2.5;       ///< v_a
    double gravity_mps2 = 9.8;         ///< g
    double wind_direction_deg = 0.0;   ///< direction the mean wind blows towards, from +x
    bool turbulence = false;           ///< seeded Dryden gusts on top of the mean wind
    double turbulence_w20_mps = 7.7;   ///< wind speed at 20 ft setting the gust intensity
  } environment;

  struct Payload {
    PayloadType type = PayloadType::fdr;
    int elements = 1400;                   ///< M (RIS)
    double element_weight_kg = 3.43e-3;    ///< E_w
    double element_power_w = 2e-6;         ///< P_e
    double controller_power_w = 0.05;      ///< P_ct
    int antennas = 12;                     ///< A_n = A_t + A_r (FDR), split evenly
    double antenna_weight_kg = 8e-3;       ///< A_w
    double transceiver_power_w = 1.5;      ///< P_R^C per antenna
    double pa_inverse_efficiency = 1.875;  ///< alpha
    double relay_max_power_dbm = 0.0;      ///< P_max
    double sic_db = -90.0;                 ///< omega
  } payload;

  struct Radio {
    /// sigma^2: Fig. 5's "-114 dB" read as dBW (Figs. 3-4: "-144 dB" = -114 dBm)
    double noise_power_dbm = -84.0;
    double bandwidth_hz = 1e6;      ///< B
    double gn_tx_power_dbm = 0.0;   ///< P_t
    double snr_threshold_db = 0.0;  ///< gamma_thr (not given in the paper)
    double wavelength_m = 0.125;    ///< lambda
    double reference_distance_m = 1.0;
    double path_loss_exponent = 2.0;  ///< n_p
    double gn_antenna_gain_db = 0.0;  ///< G_t
    double bs_antenna_gain_db = 0.0;  ///< G_r
    /// Links from the flown pose (docs/RADIO.md): RIS element pattern, array and phase
    /// alignment, FDR antenna patterns. false: the paper's ideal orientation.
    bool attitude_aware = false;
    radio::Channel channel = radio::Channel::free_space;  ///< free_space | air_to_ground

    struct Ris {
      int rows = 0;  ///< element rows (panel y); 0: the largest divisor of M <= sqrt(M)
      double spacing_m = 0.0125;  ///< element pitch (lambda/10, Table I)
      double pattern_q = 3.0;     ///< q of the element power pattern cos^q (Tang et al.)
      double element_gain_db = 9.030899869919436;  ///< G_e; lossless 2 (q + 1) = 8 for q = 3
      /// Panel frame in the body frame, roll/pitch/yaw in degrees; [180, 0, 0] faces down.
      Eigen::Vector3d mount_rpy_deg{180.0, 0.0, 0.0};
      radio::PhaseTracking phase_tracking = radio::PhaseTracking::slot;
    } ris;

    struct Fdr {
      radio::AntennaPattern pattern = radio::AntennaPattern::isotropic;
      double pattern_q = 1.0;                          ///< q of cos^q
      Eigen::Vector3d boresight_body{0.0, 0.0, -1.0};  ///< antenna boresight, body frame
    } fdr;

    struct AirToGround {
      radio::A2gEnvironment environment = radio::A2gEnvironment::urban;
      double rician_k_db = 10.0;  ///< K factor in line of sight
    } a2g;
  } radio;

  struct Planner {
    planner::Algorithm algorithm = planner::Algorithm::alg1;
    planner::ScheduleKind schedule = planner::ScheduleKind::optimal;
    /// The vehicle's own steady-flight power by default, so the plan is priced for the
    /// vehicle that flies it; the paper profile uses eqs. (17)-(20).
    planner::PowerModelKind power_model = planner::PowerModelKind::physics;
    double slot_s = 1.0;  ///< delta_t
    /// Share of the battery no plan may use (a margin for what the plan's model misses).
    /// 10 %: the plan ends above the battery failsafe's critical level (physics.battery_critical_soc,
    /// 7 % by default), which would otherwise land the vehicle from altitude on an almost empty pack.
    double energy_reserve_fraction = 0.10;
    int outer_iterations = 20;                           ///< iter_1
    int inner_iterations = 20;                           ///< iter_2
    planner::Init init = planner::Init::best;            ///< Algorithm 1's start
    planner::NSearch n_search = planner::NSearch::fast;  ///< search over N
    double milp_time_limit_s = 10.0;  ///< CBC wall-clock safety limit per PA.2 solve
    double milp_relative_gap = 1e-3;  ///< CBC relative gap
    int milp_max_nodes = 20;          ///< CBC node limit (0: none); reproducible, unlike time
    /// Algorithm 1's SCA step (planner::ScaOptions): the rate bound maximised and how the FDR
    /// relay power moves with the trajectory.
    struct Sca {
      planner::RateBound rate_bound = planner::RateBound::exact;
      planner::RelayPowerBound relay_power = planner::RelayPowerBound::tracking;
    } sca;
    /// Price the steady-flight tilt (drag against the mean wind and the slot's speed) in the
    /// planned links (needs radio.attitude_aware).
    bool attitude_aware = false;
    /// In-flight re-scheduling every this many slots (planner::replan, cosim::fly_plan); 0: off.
    int replan_every_slots = 0;
  } planner;

  struct Physics {
    Engine engine = Engine::bullet;  ///< bullet rigid body, or kinematic playback of the plan
    double step_s = 1e-3;            ///< simulation step; the radio is evaluated every step
    double log_rate_hz = 100.0;      ///< decimation of the logged time series
    double controller_rate_hz = 500.0;
    double motor_time_constant_s = 0.05;      ///< first-order thrust lag per rotor
    double yaw_moment_coefficient_m = 0.016;  ///< rotor reaction torque per newton of thrust
    double frame_height_m = 0.15;             ///< box height for the inertia
    double rotor_drag_coefficient_spm = 0.0;  ///< k of F = -k (sum T) v_rel in the rotor plane, s/m
    bool inflow_model = false;                ///< momentum-theory induced power vs airspeed
    double rotor_radius_m = 0.19;             ///< used by the inflow model only
    double max_reference_accel_mps2 = 4.0;    ///< the flyable reference's acceleration limit
    double gain_position_1ps2 = 4.0;          ///< controller k_p (per unit mass)
    double gain_velocity_1ps = 3.6;           ///< k_v
    double gain_integral_1ps3 = 0.5;          ///< k_i
    double gain_attitude_1ps2 = 144.0;        ///< k_R (per unit inertia)
    double gain_rate_1ps = 16.8;              ///< k_omega
    double max_tilt_deg = 57.3;               ///< commanded tilt limit
    PowerSource power = PowerSource::bemt;    ///< where the motors' power comes from
    GainsMode gains = GainsMode::automatic;   ///< automatic: from the rotor time constant
    double landing_speed_mps = 1.0;           ///< ground contact faster than this is a crash
    double crash_tilt_deg = 80.0;             ///< tilt beyond this is a crash
    /// Battery failsafe (physics/failsafe.hpp): levels of state of charge as PX4's
    /// BAT_LOW_THR, BAT_CRIT_THR, BAT_EMERGEN_THR, and the action.
    physics::BatteryFailsafe battery_failsafe = physics::BatteryFailsafe::land;
    double battery_low_soc = 0.15;
    double battery_critical_soc = 0.07;
    double battery_emergency_soc = 0.05;
  } physics;

  struct Mission {
    bool takeoff_landing = false;  ///< take off from a pad beside the BS and land there
    double climb_speed_mps = 2.0;  ///< vertical speed of the climb and the descent
    double pad_offset_m = 5.0;     ///< pad distance from the BS along +x
  } mission;

  struct Render {
    bool enabled = true;  ///< `skyrelay run` renders the flight into --out when true
    render::CameraKind camera = render::CameraKind::chase;
    int width_px = 960;
    int height_px = 540;
    double fps = 30.0;                                     ///< video frames per second
    double speed = 10.0;                                   ///< flight seconds per video second
    render::VideoFormat video = render::VideoFormat::mp4;  ///< H.264 via ffmpeg, or frames only
  } render;
};

/// One problem of a scenario as the loader found it: where it is and what is wrong.
struct ScenarioIssue {
  std::string source;            ///< file name, "--set", or the source name given to load_scenario
  int line = 0;                  ///< 1-based line in source; 0 when there is none (--set, defaults)
  bool builtin_default = false;  ///< the key kept its built-in default (a relation failed)
  std::string key;      ///< dotted key ("uav.mass_kg", "ground_nodes.positions_m[3]"); may be empty
  std::string message;  ///< "expected a number > 0, got -1"
};
/// The line of what() for an issue: "source:line: key: message" ("source: ..." without a
/// line, "source (built-in default): ..." for a default, no "key: " without a key).
std::string format_issue(const ScenarioIssue& issue);

/// Bad scenario input. what() names the source (file or --set), line, key and what
/// was expected, e.g. "fig5.yaml:12: uav.mass_kg: expected a number > 0, got -1", one line
/// per problem. Errors of the loader also carry those fields (issues()); errors raised outside
/// it (a check of the run) have only the text.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  /// what() is format_issue of each issue, one per line.
  explicit ScenarioError(std::vector<ScenarioIssue> issues);
  /// Empty when the error was raised from text alone.
  const std::vector<ScenarioIssue>& issues() const;

 private:
  // Shared so that copying the exception cannot throw.
  std::shared_ptr<const std::vector<ScenarioIssue>> issues_;
};

/// Where each key that a scenario file or --set gave got its value: key -> "file:line" or
/// "--set" (a later --set of a key wins over the file).
using KeyOrigins = std::map<std::string, std::string>;

/// The defaults of a profile, before any key of a file or --set. `vehicle` is the Scenario's
/// own initialisers. `paper` sets every assumption of the paper over them:
/// planner.power_model paper (eqs. (17)-(20)), physics.power table_fit (the same fit flown),
/// planner.energy_reserve_fraction 0, uav.max_accel_mps2 none (the paper's velocity may jump
/// at a slot boundary) and mission.takeoff_landing false (the flight starts and ends at altitude).
Scenario profile_defaults(Profile profile);

/// Resolves a scenario from YAML text over the built-in defaults, then applies `overrides`
/// ("dotted.key=value", value parsed as YAML) and validates. The built-in defaults are the
/// embedded default scenario (the paper's Tables I-II in the Fig. 5 setting): one set of
/// defaults, which every file inherits. `source_name` is used in error messages; `origins`,
/// if given, receives where each given key came from. Throws ScenarioError.
Scenario load_scenario(const std::string& yaml_text, const std::string& source_name,
                       const std::vector<std::string>& overrides = {},
                       KeyOrigins* origins = nullptr);

/// As load_scenario, reading the file at `path`. Throws ScenarioError (also if unreadable).
Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides = {},
                            KeyOrigins* origins = nullptr);

/// Bounds on the work one scenario can ask for, checked at load (exit 2, the message states
/// the bound) so that no input runs for hours or exhausts memory unannounced. At the paper's
/// settings a run is far inside them (N = 223 slots, 2.2e5 physics steps, 2.2e4 samples).
struct WorkLimits {
  static constexpr int kMaxSlots = 100'000;  ///< N_max = B_c / (P_hover delta_t)
  /// K x N_max: the link tables every planner fills (Algorithm 1 many times over).
  static constexpr double kMaxLinkEvaluations = 2e7;
  /// Physics steps of the longest flight the plan may ask for (N_max delta_t / step_s plus
  /// take-off and landing): about 10 minutes at 6 us per rigid-body step.
  static constexpr double kMaxPhysicsSteps = 1e8;
  /// Logged samples (flight time x physics.log_rate_hz): about 0.4 kB each in memory.
  static constexpr double kMaxLoggedSamples = 5e6;
};

/// Largest scenario or sweep file read (10^4 pinned GNs take about 0.5 MiB).
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{4} << 20;

/// The text of a scenario or sweep file: a regular file (not a directory, device or pipe)
/// of at most kMaxInputFileBytes, checked before reading. Throws ScenarioError naming it.
std::string read_input_file(const std::string& path);

/// The scenario embedded in the binary (the paper's Fig. 5 setting), with overrides.
Scenario load_default_scenario(const std::vector<std::string>& overrides = {});

/// YAML text of the embedded default scenario file.
const std::string& default_scenario_yaml();

/// Fully resolved YAML of a scenario: every key, with GN positions written out.
/// load_scenario(to_yaml(s)) reproduces s.
std::string to_yaml(const Scenario& s);

/// As to_yaml, with each key in `origins` marked by where it came from ("# <- file:line");
/// with `only_given`, only those keys (and their sections): what a file changes.
std::string to_yaml(const Scenario& s, const KeyOrigins& origins, bool only_given);

}  // namespace skyrelay::scenarios
