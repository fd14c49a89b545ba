#pragma once
// Monte Carlo parameter sweeps: a grid of scenario values x M Monte Carlo GN layouts,
// each instance planned (or planned and flown) on a pool of worker threads, journalled
// for resume, and summarised in DIR/sweep.h5. A sweep may be split into shards (one per
// machine or Slurm array task, sweep_slurm.hpp) and merged into the same sweep.h5.
//
// Instances. Instance (g, m) is grid point g (row-major over the axes, first axis
// slowest) with Monte Carlo index m. Its scenario is
//   base scenario + `scenario:` overrides + --set + grid values of g + seed = derive_seed(S, m)
// with S the sweep seed. The seed depends on m only, not on g: every grid point sees the
// same M GN layouts (common random numbers), so curves are smooth and comparisons between
// grid points are paired. An instance's result depends only on (sweep, g, m), never on the
// job count, the shard layout or the order in which instances run: the MILP schedule
// (Algorithm 1, optimal schedule on moving trajectories) stops at a node limit
// (planner.milp_max_nodes), not the clock. planner.milp_time_limit_s is a safety stop only;
// an instance that reaches it under load can end on another incumbent.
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
// Journal: DIR/journal.txt (a shard: DIR/shards/journal-I-of-N.txt), one line per finished
// instance, appended and flushed as it finishes (a SIGKILL loses only the instances in
// flight). Every journal of a folder counts: a run skips what any of them holds, and
// sweep.h5 is built from all of them, atomically (temporary file, rename), periodically and
// at the end by a one-machine run, or by `sweep merge`. A journal's header holds the sweep
// hash (file text, base scenario text, --set, --fly; not the Monte Carlo count, so `--mc`
// can grow a finished sweep); a journal of another sweep is an error.
//
// Validation: the whole sweep file is checked before anything runs or is written (see
// parse_sweep); a sweep that passes can still have instances whose plan fails (PlanError:
// recorded, counted as r_min = 0).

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
  std::vector<int> lines;       ///< sweep-file line of each point (a range: its line)
};

struct SweepSpec {
  std::string name;
  std::string source;                  ///< sweep file path (for messages)
  std::string text;                    ///< the sweep file's text
  std::string base;                    ///< "default" or the base scenario path (resolved)
  std::string base_yaml;               ///< the base scenario's text
  std::vector<std::string> overrides;  ///< `scenario:` map then --set, as key=value
  std::vector<int> override_lines;     ///< sweep-file line of each override (0: --set)
  std::vector<SweepAxis> axes;
  int monte_carlo = 1;
  std::uint64_t seed = 1;
  bool fly = false;
  bool record_gn_bits = false, record_layout = false, record_trajectory = false;
  /// Every validated grid point pins its GN positions (ground_nodes.positions_m): Monte
  /// Carlo layouts are then all the same layout.
  bool layouts_pinned = false;

  std::vector<std::size_t> shape() const;  ///< points per axis ({} without a grid)
  std::size_t grid_points() const;         ///< G (1 without a grid)
  std::size_t instances() const { return grid_points() * static_cast<std::size_t>(monte_carlo); }
  std::vector<std::size_t> unravel(std::size_t grid_index) const;  ///< per-axis indices
  /// The --set part of `overrides` (those without a sweep-file line), in order.
  std::vector<std::string> set_overrides() const;
  /// Overrides of grid point g only (the axis values), "key=value".
  std::vector<std::string> grid_overrides(std::size_t grid_index) const;
  /// Identity of the results (16 hex digits): everything but the Monte Carlo count.
  std::string hash() const;
  /// Resolved settings as YAML (what was run), stored in sweep.h5.
  std::string resolved_yaml() const;
};

/// Limits that keep a sweep's work and files bounded; a sweep beyond them is refused.
inline constexpr std::size_t kMaxAxisPoints = 1'000'000;  ///< values of one grid axis
inline constexpr std::size_t kMaxInstances = 10'000'000;  ///< grid points x Monte Carlo
inline constexpr int kMaxMonteCarlo = 1'000'000;          ///< monte_carlo / --mc
inline constexpr std::size_t kMaxShards = 100'000;        ///< N of --shard I/N
/// Grid points validated jointly as whole scenarios at load; larger grids have each axis
/// value validated on its own (a joint error then surfaces as that instance's status).
inline constexpr std::size_t kMaxJointlyValidatedPoints = 10'000;

/// Parses a sweep file's text and validates all of it before anything runs: the keys and
/// their types, every grid key and value and every case through the scenario schema
/// (with did-you-mean), the value count of each range, duplicate keys, the base file and
/// every grid point as a whole scenario. `file` names errors (file:line: key: ...) and
/// locates a relative base path. `sets` are --set overrides (after the file's
/// `scenario:` map, before the grid values). Throws SweepError listing every problem,
/// one per line.
SweepSpec parse_sweep(const std::string& text, const std::string& file,
                      const std::vector<std::string>& sets = {});
SweepSpec load_sweep_file(const std::filesystem::path& file,
                          const std::vector<std::string>& sets = {});
/// Adds --set overrides and validates again. Prefer passing them to load_sweep_file.
void add_overrides(SweepSpec& spec, const std::vector<std::string>& sets);
/// Sets M (`--mc`), refusing values outside [1, kMaxMonteCarlo] or more than kMaxInstances
/// instances. Throws SweepError.
void set_monte_carlo(SweepSpec& spec, long monte_carlo);
/// Valid but probably unintended settings, one sentence each (the CLI prints them).
std::vector<std::string> sweep_warnings(const SweepSpec& spec);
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

/// Runs one instance: plans it (and flies it when spec.fly) with planner_threads threads
/// (PlannerOptions::threads; the result is the same for any count). Never throws for a
/// failing instance: the failure is its status and reason.
InstanceResult run_instance(const SweepSpec& spec, std::size_t grid_index, int mc_index,
                            int planner_threads = 1);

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

/// A deterministic share of a sweep: shard `index` of `count`, 0 <= index < count.
/// Shards are interleaved over the run order (instance j of the order goes to shard
/// j mod count), so Algorithm 1's uneven costs along an axis spread over every shard.
struct Shard {
  int index = 0;
  int count = 1;
  bool whole() const { return count == 1; }
  friend bool operator==(const Shard&, const Shard&) = default;
};
/// "I/N" with 0 <= I < N (Slurm's array task id / array size). Throws SweepError.
Shard parse_shard(const std::string& text);
std::string to_string(const Shard& s);  ///< "I/N"
/// The order instances run in: Monte Carlo index outermost, so a partial sweep covers the
/// whole grid with fewer layouts (entries are instance indices g * M + m).
std::vector<std::size_t> run_order(const SweepSpec& spec);
/// The instances of `shard`, in run order.
std::vector<std::size_t> shard_instances(const SweepSpec& spec, const Shard& shard);
/// The shard (of `count`) that instance i = g * M + m belongs to, without listing any share.
int shard_of(const SweepSpec& spec, std::size_t instance, int count);

/// The files of a sweep folder. Every writer has its own files, so shards running at
/// once on a shared file system never write the same file.
///   sweep.h5, journal.txt (+ .lock)   the sweep run on one machine, and the merge
///   sweep-spec.yaml                   the sweep as run (file text, base, --set, --mc, --fly)
///   shards/journal-I-of-N.txt (+ .lock), shards/progress-I-of-N.txt   shard I of N
///   progress.txt                      the one-machine run's progress
///   slurm/                            job scripts, submission record, task output
struct SweepDir {
  std::filesystem::path root;
  std::filesystem::path h5() const { return root / "sweep.h5"; }
  std::filesystem::path spec() const { return root / "sweep-spec.yaml"; }
  std::filesystem::path journal(const Shard& s) const;
  std::filesystem::path progress(const Shard& s) const;
  std::filesystem::path slurm() const { return root / "slurm"; }
};

/// Writes DIR/sweep-spec.yaml (atomically; unchanged if identical). Throws SweepError if
/// the folder holds another sweep.
void write_sweep_dir_spec(const SweepSpec& spec, const std::filesystem::path& dir);
/// The sweep a folder holds, rebuilt from DIR/sweep-spec.yaml without reading the sweep
/// or base file again (they may have moved). Throws SweepError.
SweepSpec load_sweep_dir_spec(const std::filesystem::path& dir);

/// Finished instances of `spec` from every journal in `dir` (journal.txt and every
/// shard's), read only: results indexed g * M + m with `done` flags. Records of another
/// Monte Carlo count are matched by (g, m, seed). Throws SweepError for a journal of
/// another sweep.
struct Collected {
  std::vector<InstanceResult> results;
  std::vector<char> done;
  std::size_t n_done = 0, journals = 0;
  /// "FILE:LINE: ..." for each journal line that failed its checksum or did not parse.
  std::vector<std::string> skipped;
};
Collected collect_journals(const SweepSpec& spec, const std::filesystem::path& dir);

struct SweepOptions {
  int jobs = 0;  ///< worker threads; 0: std::thread::hardware_concurrency()
  /// Planner threads of each instance (PlannerOptions::threads, 0: every core). The jobs
  /// already keep the cores busy, so 1; more only helps a sweep of fewer instances than
  /// cores. Results do not depend on it.
  int planner_threads = 1;
  /// Run only this share; a shard writes its own journal and no sweep.h5 (`sweep merge`).
  Shard shard;
  /// Checked between instances: when set, no new instance starts, those in flight finish.
  const std::atomic<bool>* cancel = nullptr;
  /// Stop after this many newly run instances (< 0: no limit); a test hook for resume.
  long max_new_instances = -1;
  double checkpoint_interval_s = 30.0;  ///< rebuild sweep.h5 from the results this often
  std::function<void(const SweepProgress&)> progress;  ///< called from the calling thread
  double progress_interval_s = 0.25;
  double progress_file_interval_s = 5.0;  ///< rewrite the folder's progress file this often
};

struct SweepOutcome {
  std::size_t total = 0;  ///< instances of this run's share (all of them unsharded)
  std::size_t resumed = 0, run = 0, failed = 0;
  bool complete = false;  ///< every instance of the share finished
  double wall_time_s = 0.0;
  std::filesystem::path h5_path;  ///< empty for a shard
  std::filesystem::path journal_path;
  std::vector<std::string> skipped;  ///< journal lines skipped, as Collected::skipped
};

/// Runs (or resumes) a sweep, or one shard of it, into out_dir. Instances already in any
/// journal of the folder are not run again. Throws SweepError for a journal of another
/// sweep or an unusable folder.
SweepOutcome run_sweep(const SweepSpec& spec, const std::filesystem::path& out_dir,
                       const SweepOptions& options);

struct MergeOutcome {
  std::size_t total = 0, done = 0, journals = 0;
  std::vector<std::size_t> missing;  ///< instance indices g * M + m not in any journal
  bool complete = false;
  std::filesystem::path h5_path;
  std::vector<std::string> skipped;  ///< journal lines skipped, as Collected::skipped
};
/// Builds DIR/sweep.h5 from every journal in DIR, for the sweep in DIR/sweep-spec.yaml.
/// Identical, but for wall times, to the sweep run on one machine. An incomplete merge
/// still writes sweep.h5 (complete = 0) and lists what is missing.
MergeOutcome merge_sweep(const std::filesystem::path& dir);
/// As merge_sweep, for the sweep already loaded from DIR/sweep-spec.yaml.
MergeOutcome merge_sweep(const SweepSpec& spec, const std::filesystem::path& dir);
/// True if DIR/sweep.h5 exists and holds this sweep complete.
bool sweep_h5_complete(const SweepSpec& spec, const std::filesystem::path& dir);
/// "3, 7, 11-14 (shard 1/4: 5)" style summary of missing instances, at most `max_items`.
std::string describe_missing(const SweepSpec& spec, const std::vector<std::size_t>& missing,
                             int shard_count, std::size_t max_items = 20);

/// Progress of one shard (or of the one-machine run), from the folder's files.
struct ShardStatus {
  Shard shard;
  std::size_t done = 0, total = 0;  ///< instances of the share found in any journal
  bool started = false;             ///< a progress file or journal exists
  bool running = false;             ///< its progress file was updated recently, not finished
  double rate_per_s = 0.0;          ///< of its current session
  double eta_s = kNaN;              ///< running shards only
  double since_update_s = kNaN;
  std::string host;
};
struct SweepStatus {
  std::string name, hash;
  std::size_t total = 0, done = 0, failed = 0;
  int shard_count = 1;  ///< the layout shown: the Slurm submission's or the latest shard's
  std::vector<ShardStatus> shards;
  double mean_instance_s = kNaN;   ///< mean wall time of the finished instances
  double remaining_core_s = kNaN;  ///< (total - done) x mean_instance_s
  double eta_s = kNaN;             ///< the latest running shard's ETA
  bool h5_complete = false;        ///< DIR/sweep.h5 exists and says complete
  /// Files of the folder that could not be used (a progress file that does not parse, a
  /// journal line that fails its checksum), one "FILE[:LINE]: why" each.
  std::vector<std::string> warnings;
};
/// The shard count N a folder was last run with: its latest Slurm submission's, else its
/// newest shard journal's, else 1.
int sweep_shard_layout(const std::filesystem::path& dir);
/// What a sweep folder holds and how far it got. `shard_count` > 0 picks the layout.
SweepStatus sweep_status(const std::filesystem::path& dir, int shard_count = 0);

/// The per-instance columns of sweep.h5 (/instances), I = G * M entries each, and the
/// record extras (empty when not recorded).
struct InstanceColumns {
  std::vector<std::int32_t> grid_index, mc_index, status, slots, done;
  std::vector<std::uint64_t> seed;
  std::vector<std::string> reason;
  std::vector<double> r_min_bits, energy_j, wall_time_s, flown_r_min_bits, flown_energy_j,
      energy_error_j, energy_error_rel;
  std::vector<double> gn_bits;        ///< I x k_max, NaN-padded
  std::vector<double> gn_position_m;  ///< I x k_max x 2, NaN-padded
  std::vector<std::int32_t> trajectory_offset, trajectory_served_gn;
  std::vector<double> trajectory_position_m;
};
/// The statistics of one grid point over its Monte Carlo instances (/stats; rules in the
/// header comment above).
struct GridPointStats {
  std::size_t n_done = 0, n_ok = 0, n_infeasible = 0, n_failed = 0;
  double outage_fraction = kNaN;
  SampleStats r_min_bits, flown_r_min_bits;
  double slots_mean = kNaN, energy_j_mean = kNaN, wall_time_s_mean = kNaN;
  double energy_error_rel_mean = kNaN, energy_error_rel_max_abs = kNaN;
};
struct SweepAggregate {
  InstanceColumns instances;
  std::vector<GridPointStats> points;  ///< G, row-major over the axes
  std::size_t n_done = 0, k_max = 0;
};
/// Everything sweep.h5 holds, computed from results indexed g * M + m (`done` flags which
/// finished). Pure: no file is touched.
SweepAggregate aggregate_sweep(const SweepSpec& spec, const std::vector<InstanceResult>& results,
                               const std::vector<char>& done);
/// Writes sweep.h5 from an aggregate, atomically. Never makes a sweep.h5 less complete:
/// if `file` already holds this sweep (same hash and instance count) with an instance done
/// that the aggregate lacks (a journal removed, damaged or unreadable), it is kept and
/// SweepError says how many would be lost. Throws H5Error for a failed write.
void write_sweep_h5(const std::filesystem::path& file, const SweepSpec& spec,
                    const SweepAggregate& aggregate);
/// aggregate_sweep, then write_sweep_h5.
void write_sweep_h5(const std::filesystem::path& file, const SweepSpec& spec,
                    const std::vector<InstanceResult>& results, const std::vector<char>& done);

/// A progress printer for stderr: a redrawn bar on a terminal, else a plain line every
/// `line_interval_s`.
std::function<void(const SweepProgress&)> stderr_progress(bool terminal,
                                                          double line_interval_s = 10.0);

}  // namespace skyrelay::cosim
