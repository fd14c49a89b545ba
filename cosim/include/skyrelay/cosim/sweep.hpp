#pragma once
// Monte Carlo parameter sweeps: a grid of scenario values x M Monte Carlo GN layouts,
// each instance planned (or planned and flown) on a pool of worker threads, journalled
// for resume, and summarised in DIR/sweep.h5.
//
// Instances. Instance (g, m) is grid point g (row-major over the axes, first axis
// slowest) with Monte Carlo index m. Its scenario is
//   base scenario + `scenario:` overrides + --set + grid values of g + seed = derive_seed(S, m)
// with S the sweep seed. The seed depends on m only, not on g: every grid point sees the
// same M GN layouts (common random numbers), so curves are smooth and comparisons between
// grid points are paired. An instance's result depends only on (sweep, g, m), never on the
// job count or the order in which instances run, as far as the planner is deterministic:
// the MILP schedule (Algorithm 1, optimal schedule on moving trajectories) stops at CBC's
// wall-clock planner.milp_time_limit_s, so under load its incumbent can differ.
//
// Sweep file (YAML):
//   name: fig3_ris_elements          # optional; defaults to the file's stem
//   base: default                    # `default` (embedded) or a scenario path relative to this
//   file scenario: {payload.type: ris}    # optional overrides over base (nested or dotted keys)
//   monte_carlo: 50                  # M (`--mc` overrides)
//   seed: 2024                       # sweep seed S
//   fly: false                       # also fly every instance (`--fly`)
//   grid:                            # axes in this order; the grid is their Cartesian product
//     area.side_m: [750, 500, 250]                       # a list of values
//     payload.elements: {start: 600, stop: 1600, step: 50}  # inclusive range
//     method:                                            # a case axis: labelled override sets
//       - {label: circle, planner.algorithm: circle, planner.schedule: benchmark}
//       - {label: alg1, planner.algorithm: alg1}
//   record: [gn_bits, layout, trajectory]   # optional per-instance extras
//
// DIR/sweep.h5 (I = G * M instances, index i = g * M + m; D axes of n_1..n_D points):
//   /            attrs sweep_name, sweep_file (text), sweep_source, sweep_hash, resolved (YAML),
//                seed, monte_carlo, grid_points, instances, done, complete (0/1), fly,
//                interval ("student-t 95% two-sided of the mean"), statistics, skyrelay_version
//   /grid/<axis> (n_d) values (double, or strings for non-numeric axes): dimension scales;
//                attrs key, axis (position)
//   /grid/point_index (G, D) int32; /grid/overrides (G) strings ("k=v; k=v")
//   /instances/  grid_index, mc_index, status (I) int32; seed (I) uint64; reason (I) strings;
//                r_min_bits, energy_j, wall_time_s (I); slots (I) int32; done (I) int32;
//                fly: flown_r_min_bits, flown_energy_j, energy_error_j, energy_error_rel (I);
//                record gn_bits: gn_bits (I, K); layout: gn_position_m (I, K, 2);
//                trajectory: trajectory_offset (I + 1), trajectory_position_m (T, 3),
//                trajectory_served_gn (T) (rows of instance i: offset[i] .. offset[i+1])
//   /stats/      per grid point, shape (n_1, ..., n_D) with the /grid scales attached:
//                n_done, n_ok, n_infeasible, n_failed (int32), outage_fraction,
//                r_min_bits_{mean,std,ci_low,ci_high}, slots_mean, energy_j_mean,
//                wall_time_s_mean; fly: flown_r_min_bits_{mean,std,ci_low,ci_high},
//                energy_error_rel_{mean,max_abs}
// Statistics of r_min are over the ok instances (outages, r_min = 0, as zeros) and the
// plan_error ones as zeros too (the request cannot be met: nothing is delivered);
// scenario_error and failed instances have no value and are left out. outage_fraction =
// (r_min == 0 + plan_error + failed) / done. slots and energy means are over ok instances.
//
// Journal: DIR/journal.txt, one line per finished instance, appended and flushed as it
// finishes (a SIGKILL loses only the instances in flight). sweep.h5 is rebuilt from it
// atomically (temporary file, rename) periodically and at the end. Its header holds the
// sweep hash (file text, base scenario text, --set, --fly; not the Monte Carlo count, so
// `--mc` can grow a finished sweep); a journal of another sweep is an error.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim {

/// Bad sweep file or unusable output folder. what() names the file.
class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One axis of the grid: a scenario key and its values, or a list of labelled cases.
struct SweepAxis {
  std::string name;                 ///< scenario key ("payload.elements") or case axis name
  bool is_case = false;             ///< labelled override sets rather than one key
  std::vector<std::string> labels;  ///< value text of each point (the scale)
  std::vector<std::vector<std::string>> overrides;  ///< per point: "key=value" to apply
  std::vector<double> numeric;  ///< the labels as numbers when all are; else empty
};

struct SweepSpec {
  std::string name;
  std::string source;                  ///< sweep file path (for messages)
  std::string text;                    ///< the sweep file's text
  std::string base;                    ///< "default" or the base scenario path (resolved)
  std::string base_yaml;               ///< the base scenario's text
  std::vector<std::string> overrides;  ///< `scenario:` map then --set, as key=value
  std::vector<SweepAxis> axes;
  int monte_carlo = 1;
  std::uint64_t seed = 1;
  bool fly = false;
  bool record_gn_bits = false, record_layout = false, record_trajectory = false;

  std::vector<std::size_t> shape() const;  ///< points per axis ({} without a grid)
  std::size_t grid_points() const;         ///< G (1 without a grid)
  std::size_t instances() const { return grid_points() * static_cast<std::size_t>(monte_carlo); }
  std::vector<std::size_t> unravel(std::size_t grid_index) const;  ///< per-axis indices
  /// Overrides of grid point g only (the axis values), "key=value".
  std::vector<std::string> grid_overrides(std::size_t grid_index) const;
  /// Identity of the results (16 hex digits): everything but the Monte Carlo count.
  std::string hash() const;
  /// Resolved settings as YAML (what was run), stored in sweep.h5.
  std::string resolved_yaml() const;
};

/// Parses a sweep file's text; `file` names errors and locates a relative base path.
/// Throws SweepError (bad sweep keys) or scenarios::ScenarioError (bad base scenario).
SweepSpec parse_sweep(const std::string& text, const std::string& file);
SweepSpec load_sweep_file(const std::filesystem::path& file);
/// Adds --set overrides (after the file's `scenario:` map, before the grid values).
void add_overrides(SweepSpec& spec, const std::vector<std::string>& sets);

/// derive_seed(spec.seed, mc_index): the seed of every instance with that index.
std::uint64_t instance_seed(const SweepSpec& spec, int mc_index);
/// The resolved scenario of instance (g, m). Throws scenarios::ScenarioError.
scenarios::Scenario instance_scenario(const SweepSpec& spec, std::size_t grid_index, int mc_index);

enum class InstanceStatus : std::int32_t {
  ok = 0,
  plan_error = 1,      ///< planner::PlanError: the request cannot be met
  scenario_error = 2,  ///< the grid point is not a valid scenario
  failed = 3,          ///< any other exception (solver, I/O, ...)
};
const char* to_string(InstanceStatus s);

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct InstanceResult {
  std::int32_t grid_index = 0, mc_index = 0;
  std::uint64_t seed = 0;
  InstanceStatus status = InstanceStatus::ok;
  std::string reason;  ///< empty when ok
  double r_min_bits = 0.0, energy_j = 0.0, wall_time_s = 0.0;
  std::int32_t slots = 0;
  double flown_r_min_bits = kNaN, flown_energy_j = kNaN;  ///< --fly only
  std::vector<double> gn_bits;                            ///< record gn_bits (K)
  std::vector<double> gn_position_m;                      ///< record layout (K x 2, row-major)
  std::vector<double> trajectory_m;                       ///< record trajectory (N x 3, row-major)
  std::vector<std::int32_t> served_gn;                    ///< record trajectory (N)
};

/// Runs one instance: plans it (and flies it when spec.fly). Never throws for a failing
/// instance: the failure is its status and reason.
InstanceResult run_instance(const SweepSpec& spec, std::size_t grid_index, int mc_index);

/// Mean, sample standard deviation and the two-sided 95% Student-t interval of the mean
/// (mean +- t_{0.975, n-1} s / sqrt(n)); n < 2 gives std = 0 and a NaN interval.
struct SampleStats {
  std::size_t n = 0;
  double mean = kNaN, std = kNaN, ci_low = kNaN, ci_high = kNaN;
};
SampleStats sample_stats(std::span<const double> values);
/// Quantile of Student's t distribution with `dof` degrees of freedom, p in (0, 1).
double student_t_quantile(double p, double dof);

struct SweepProgress {
  std::size_t done = 0;  ///< finished instances, resumed ones included
  std::size_t total = 0;
  std::size_t resumed = 0;  ///< taken from the journal
  std::size_t failed = 0;
  double rate_per_s = 0.0;  ///< instances run in this session per second
  double eta_s = kNaN;
  double elapsed_s = 0.0;
  bool final = false;  ///< last call
};

struct SweepOptions {
  int jobs = 0;  ///< worker threads; 0: std::thread::hardware_concurrency()
  /// Checked between instances: when set, no new instance starts, those in flight finish.
  const std::atomic<bool>* cancel = nullptr;
  /// Stop after this many newly run instances (< 0: no limit); a test hook for resume.
  long max_new_instances = -1;
  double checkpoint_interval_s = 30.0;  ///< rebuild sweep.h5 from the results this often
  std::function<void(const SweepProgress&)> progress;  ///< called from the calling thread
  double progress_interval_s = 0.25;
};

struct SweepOutcome {
  std::size_t total = 0, resumed = 0, run = 0, failed = 0;
  bool complete = false;  ///< every instance finished
  double wall_time_s = 0.0;
  std::filesystem::path h5_path, journal_path;
};

/// Runs (or resumes) a sweep into out_dir. Throws SweepError for a journal of another
/// sweep or an unusable folder.
SweepOutcome run_sweep(const SweepSpec& spec, const std::filesystem::path& out_dir,
                       const SweepOptions& options);

/// Writes sweep.h5 from results indexed g * M + m (entries with a negative grid_index are
/// not done). Atomic. Throws H5Error.
void write_sweep_h5(const std::filesystem::path& file, const SweepSpec& spec,
                    const std::vector<InstanceResult>& results, const std::vector<char>& done);

/// A progress printer for stderr: a redrawn bar on a terminal, else a plain line every
/// `line_interval_s`.
std::function<void(const SweepProgress&)> stderr_progress(bool terminal,
                                                          double line_interval_s = 10.0);

}  // namespace skyrelay::cosim
