#pragma once
// The planner's product: a trajectory of N slot waypoints, a TDMA schedule, and
// what the analytic models predict for them.

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "skyrelay/common/cancel.hpp"
#include "skyrelay/common/names.hpp"
#include "skyrelay/planner/power.hpp"
#include "skyrelay/planner/schedule.hpp"
#include "skyrelay/radio/link.hpp"
#include "skyrelay/radio/oriented.hpp"

namespace skyrelay::planner {

/// Steady flight of a quadrotor (planner.attitude_aware): the rotors' thrust balances weight
/// and body drag, T = m g e_z - F_drag with F_drag = -1/2 rho C_D A |v_rel| v_rel and
/// v_rel = v - wind, so the body z axis tilts by arctan(|F_drag| / (m g)) into the relative
/// wind; yaw is held at 0.
struct SteadyTilt {
  bool enabled = false;
  double mass_kg = 0.0;       ///< frame + payload
  double drag_area_m2 = 0.0;  ///< horizontal C_D A
  double air_density_kgpm3 = 1.225;
  double gravity_mps2 = 9.8;
  Eigen::Vector3d wind_world_mps = Eigen::Vector3d::Zero();  ///< mean wind (blowing towards)
};

/// R_world_body of steady flight at velocity v (world frame, m/s), see SteadyTilt.
Eigen::Matrix3d steady_R_world_body(const SteadyTilt& tilt, const Eigen::Vector3d& v_world_mps);

/// What the planner plans for. Immutable.
struct Problem {
  std::vector<Eigen::Vector3d> gn_world_m;  ///< K ground nodes
  Eigen::Vector3d bs_world_m{0.0, 0.0, 15.0};
  double altitude_m = 100.0;   ///< H_u
  double area_side_m = 750.0;  ///< L; C6 keeps q in [-L/2, L/2]^2
  radio::LinkModel link;
  PowerParams power;
  /// Links from the pose (radio v2); the planner uses them only when tilt.enabled.
  radio::OrientedModel oriented;
  SteadyTilt tilt;  ///< planner.attitude_aware: price the steady tilt in the links
};

/// The pose the plan assumes in slot n of trajectory q: at q[n], level (the paper), or with
/// tilt.enabled at the steady tilt of the slot's velocity (q[n] - q[n-1]) / delta_t, q[-1] :=
/// q[N-1]. The RIS phases of slot n are aligned to it.
radio::Pose nominal_pose(const Problem& problem, const std::vector<Eigen::Vector3d>& q_world_m,
                         std::size_t n);

/// The link the plan prices for GN k in slot n: radio::evaluate at q[n] (the paper), or with
/// tilt.enabled radio::evaluate_oriented at nominal_pose() with phases aligned to it.
radio::LinkSample planned_link(const Problem& problem, std::size_t k,
                               const std::vector<Eigen::Vector3d>& q_world_m, std::size_t n);

enum class Algorithm { hover, circle, rhombus, spiral, alg1 };
enum class ScheduleKind { benchmark, optimal };

/// Initial trajectory Q_init of Algorithm 1 for each N (planner.init). `tour` visits
/// every GN (see tour_trajectory in trajectory.hpp). `best` tries hover, the three
/// benchmark shapes and the tour at that N, ranks them by a cheap schedule (LP rounding,
/// schedule.hpp), and starts from the best with its optimal (MILP) schedule. `hover_point`
/// flies to the max-min hover point (max_min_hover_point in trajectory.hpp), hovers and returns;
/// `best` includes it.
enum class Init { hover, circle, rhombus, spiral, tour, hover_point, best };
/// How the slot count N in [N_min, N_max] is chosen (planner.n_search): every N, or a
/// golden-section search on the integers (r_min(N) is close to unimodal) followed by
/// a local refinement around the best N found.
enum class NSearch { exhaustive, fast };
/// Which bound of the FDR/RIS rate the SCA step maximises (planner.sca.rate_bound).
/// exact: tangent of log2(1 + gamma) in d^2, a global under-estimator of the true rate
/// (C8 of PQ.3 without approximation). high_snr: the paper's log2(gamma) of PQ.4 with
/// the correct tangent of 2^r; it under-estimates more at SNRs near the threshold.
enum class RateBound { exact, high_snr };
/// How the FDR step treats the relay power P_u[n] (planner.sca.relay_power).
/// fixed: P_u at the current iterate's Remark 1 value, as in the paper's PQ.4-FDR; a point
/// where the two hops balance is then nearly stationary (one hop's bound can only rise if
/// the other's falls). tracking: P_u[n] follows the move, P_u = P_u0 (u2/u2_0)^(n_p/4)
/// (u1_0/u1)^(n_p/4) in the tangent-bounded distances, which keeps the hops balanced, with
/// a convex row keeping it <= P_max; the bound stays a global under-estimator.
enum class RelayPowerBound { fixed, tracking };

/// The one name table of each choice (scenario keys, logs, summaries).
inline constexpr NameTable<Algorithm, 5> kAlgorithmNames{{{"hover", Algorithm::hover},
                                                          {"circle", Algorithm::circle},
                                                          {"rhombus", Algorithm::rhombus},
                                                          {"spiral", Algorithm::spiral},
                                                          {"alg1", Algorithm::alg1}}};
inline constexpr NameTable<ScheduleKind, 2> kScheduleNames{
    {{"benchmark", ScheduleKind::benchmark}, {"optimal", ScheduleKind::optimal}}};
inline constexpr NameTable<Init, 7> kInitNames{{{"hover", Init::hover},
                                                {"circle", Init::circle},
                                                {"rhombus", Init::rhombus},
                                                {"spiral", Init::spiral},
                                                {"tour", Init::tour},
                                                {"hover_point", Init::hover_point},
                                                {"best", Init::best}}};
inline constexpr NameTable<NSearch, 2> kNSearchNames{
    {{"fast", NSearch::fast}, {"exhaustive", NSearch::exhaustive}}};
inline constexpr NameTable<RateBound, 2> kRateBoundNames{
    {{"exact", RateBound::exact}, {"high_snr", RateBound::high_snr}}};
inline constexpr NameTable<RelayPowerBound, 2> kRelayPowerBoundNames{
    {{"tracking", RelayPowerBound::tracking}, {"fixed", RelayPowerBound::fixed}}};

/// Controls of one SCA trajectory step (PQ.4-RIS / PQ.4-FDR) and of the SCA loop.
struct ScaOptions {
  /// Per-slot displacements are linear in this many control points (piecewise linear
  /// in the slot index; first and last fixed at the BS). 0: automatic, N/4 in [8, 24]
  /// (the cap keeps a step's cost linear in N; see docs/PERFORMANCE.md).
  int control_points = 0;
  double trust_region_m = 25.0;  ///< initial max move of a control point per step (each axis)
  double tolerance = 1e-3;       ///< stop when r_min improves by less than this fraction
  int max_evaluations = 400;     ///< NLopt evaluations per step
  /// Sharpness of the smooth minimum of the two FDR hop bounds, per bit/s/Hz; the
  /// smooth minimum is below the true one by at most ln(2)/sharpness per slot.
  double softmin_sharpness = 200.0;
  /// Smoothing length of |q[n] - q[n-1]| in the energy constraint (eq. (20) is not
  /// differentiable at hover); sqrt(d^2 + eps^2) >= |d| keeps the bound conservative.
  double speed_smoothing_m = 1e-3;
  RateBound rate_bound = RateBound::exact;
  RelayPowerBound relay_power = RelayPowerBound::tracking;
};

struct PlannerOptions {
  Algorithm algorithm = Algorithm::hover;
  ScheduleKind schedule = ScheduleKind::optimal;
  int outer_iterations = 20;         ///< iter_1
  int inner_iterations = 20;         ///< iter_2
  Init init = Init::best;            ///< planner.init (alg1)
  NSearch n_search = NSearch::fast;  ///< planner.n_search (alg1 and the benchmarks)
  /// planner.milp_time_limit_s / milp_relative_gap / milp_max_nodes. Algorithm 1 solves PA.2
  /// many times and CBC finds its incumbent early but proves the max-min optimum slowly, so
  /// each solve stops after 20 branch-and-bound nodes: a limit that, unlike a time limit, gives
  /// the same schedule on any machine and load. The 10 s time limit is only a safety net.
  MilpOptions milp{10.0, 1e-3, 20};
  /// planner.sca.rate_bound and planner.sca.relay_power; the other fields (trust region,
  /// control points, evaluations, tolerance, smoothing) are tuned values that only code sets.
  ScaOptions sca;
  /// Alternation (iter_1 loop) stops when r_min improves by less than this fraction.
  double outer_tolerance = 1e-3;
  /// Threads of the search over N (alg1 and the benchmark shapes); 0: every core
  /// (std::thread::hardware_concurrency()). Slot counts are planned independently, so the
  /// plan is the same for any count; only the wall time changes. Negative: make_plan throws
  /// std::invalid_argument.
  int threads = 0;
  /// Polled before each slot count N is planned and each outer iteration of Algorithm 1;
  /// make_plan throws skyrelay::Cancelled when it returns true. Always called on the thread
  /// that called make_plan (with threads > 1 every 20 ms while the workers run).
  CancelCheck cancel;
  /// Slot counts tried, Algorithm 1's outer iterations; called on the thread that called
  /// make_plan, never concurrently. With threads > 1, "planning" counts finished slot counts
  /// and the outer iterations are those of one of the slot counts in flight.
  ProgressReport progress;
};

/// Numerical outcome of planning, stored in the log and printed by the CLI.
struct PlanSummary {
  std::string algorithm;
  std::string schedule;
  std::string schedule_status;  ///< e.g. "optimal"
  std::string termination;      ///< why planning stopped
  int iterations = 0;
  int slots = 0;      ///< N
  int min_slots = 0;  ///< N_min (all slots at v_max, relay at P_max)
  int max_slots = 0;  ///< N_max (all slots hovering, relay idle)
  double r_min_bits = 0.0;
  double schedule_bound_bits = 0.0;  ///< LP bound of the schedule for this trajectory
  double schedule_gap = 0.0;
  double energy_j = 0.0;  ///< analytic energy of the plan, sum P_d[n] delta_t
  double wall_time_s = 0.0;
  std::vector<int> outage_gns;  ///< GNs that receive no bits (below the threshold or unserved)
  std::string init;             ///< initial trajectory of the chosen N (alg1), or the shape
  double size_m = 0.0;          ///< benchmark size R (see trajectory.hpp); 0 otherwise
  int sca_steps = 0;            ///< accepted SCA steps for the chosen N (alg1)
  int candidates = 0;           ///< slot counts N evaluated by the search
};

struct Plan {
  double slot_s = 1.0;
  std::vector<Eigen::Vector3d> position_m;  ///< q[n], world frame (N)
  std::vector<int> served_gn;               ///< a[n]: GN index or -1 (N)
  std::vector<double> slot_speed_mps;       ///< v[n] (N)
  std::vector<double> slot_relay_power_w;   ///< P_u[n] (N), 0 for the RIS or idle slots
  std::vector<double> slot_snr;             ///< served GN's SNR, linear (N), 0 if idle
  std::vector<double> slot_rate_bps;        ///< served GN's rate (N)
  std::vector<double> slot_power_w;         ///< P_d[n], eq. (14) (N)
  Eigen::VectorXd gn_bits;                  ///< bits per GN over the flight (K)
  PlanSummary summary;
  // Search traces (empty for planners that do not search): r_min per candidate N,
  // and r_min after every outer iteration of Algorithm 1.
  std::vector<int> n_sweep_slots;
  std::vector<double> n_sweep_r_min_bits;
  std::vector<double> iterations_r_min_bits;
};

/// Planning failed: the request cannot be met (battery too small for one slot, ...).
class PlanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Rate of every GN at every waypoint if served there (K x N), and the relay power
/// that goes with it (K x N; zero for the RIS).
void link_tables(const Problem& problem, const std::vector<Eigen::Vector3d>& q_world_m,
                 Eigen::MatrixXd& rate_bps, Eigen::MatrixXd& relay_power_w,
                 Eigen::MatrixXd* snr = nullptr);

/// Fills a plan's per-slot columns (speed, relay power, SNR, rate, power), gn_bits,
/// r_min and energy from its positions and schedule.
void evaluate_plan(const Problem& problem, Plan& plan);

/// One limit a plan breaks (check_plan).
enum class PlanLimit { finite, closure, speed, acceleration, area, altitude, energy };
inline constexpr NameTable<PlanLimit, 7> kPlanLimitNames{{{"finite", PlanLimit::finite},
                                                          {"closure", PlanLimit::closure},
                                                          {"speed", PlanLimit::speed},
                                                          {"acceleration", PlanLimit::acceleration},
                                                          {"area", PlanLimit::area},
                                                          {"altitude", PlanLimit::altitude},
                                                          {"energy", PlanLimit::energy}}};
struct PlanViolation {
  PlanLimit limit = PlanLimit::finite;
  int slot = -1;        ///< slot (or waypoint) index n where it is broken; -1: the whole plan
  double value = 0.0;   ///< what the plan has there (m/s, m/s^2, m, J)
  double bound = 0.0;   ///< the limit
  std::string message;  ///< "slot 12: speed 90.1 m/s above v_max 17.2 m/s by 72.9 m/s"
};

/// Every limit the vehicle must keep to fly plan on its timeline, checked on the plan as given
/// (its positions and schedule; the columns are re-evaluated under problem's power model):
/// finite waypoints and a schedule of N entries in [-1, K); C1 closure q[0] = q[N-1]; C2 speed
/// |q[n] - q[n-1]| / delta_t <= v_max; acceleration |q[n+1] - 2 q[n] + q[n-1]| / delta_t^2 <=
/// a_max (cyclic); C6 the area box; the flight altitude; C4 energy sum P_d[n] delta_t <= the
/// usable budget (power.battery_j). Tolerances: 1e-6 m for closure, area and altitude (relative
/// to the altitude above 1 m), relative 1e-9 for the speed and 1e-6 for the acceleration, none
/// for the energy. The SCA accepts a step by the same check (trajectory_violation), so every plan
/// of the planner passes it. At most `max_reported` violations per limit are listed, in slot
/// order. Empty: the plan can be flown.
std::vector<PlanViolation> check_plan(const Problem& problem, const Plan& plan,
                                      std::size_t max_reported = 3);

/// Plans a flight. Throws PlanError when it cannot (with a message saying why), Cancelled when
/// options.cancel asks it to stop.
Plan make_plan(const Problem& problem, const PlannerOptions& options);

std::string to_string(Algorithm a);
std::string to_string(ScheduleKind s);
std::string to_string(Init i);
std::string to_string(NSearch s);

}  // namespace skyrelay::planner
