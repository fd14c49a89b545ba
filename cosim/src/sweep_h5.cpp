// sweep.h5: the pure aggregation of a sweep's results and the file written from it.

#include <algorithm>
#include <cmath>
#include <span>
#include <type_traits>

#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/sweep.hpp"
#include "sweep_files.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
using detail::join;

// ---------------------------------------------------------------------------------------
// sweep.h5.

DatasetSpec spec_of(std::vector<std::uint64_t> dims, std::string units, std::string description) {
  DatasetSpec s;
  s.dims = std::move(dims);
  s.units = std::move(units);
  s.description = std::move(description);
  return s;
}

/// An instance's result or a statistic: missing (NaN in memory) for an instance not done or
/// failed, or a statistic of too few samples; written as kMissingValue with `_FillValue`.
DatasetSpec result_spec(std::vector<std::uint64_t> dims, std::string units,
                        std::string description) {
  DatasetSpec s = spec_of(std::move(dims), std::move(units), std::move(description));
  s.missing_allowed = true;
  return s;
}

/// The instances the sweep.h5 at `file` holds done, if it is this sweep's; empty otherwise
/// (missing, a link, unreadable, another sweep: nothing of this sweep to lose).
std::vector<std::int32_t> done_in_existing(const fs::path& file, const SweepSpec& spec) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(file, ec))) return {};
  try {
    H5Reader r(file);
    if (r.attr_string("/", "sweep_hash") != spec.hash() ||
        r.attr_int("/", "instances") != static_cast<std::int64_t>(spec.instances())) {
      return {};
    }
    std::vector<std::int32_t> done = r.read_int("/instances/done");
    if (done.size() != spec.instances()) return {};
    return done;
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace

void detail::refuse_losing_instances(const fs::path& file, const SweepSpec& spec,
                                     const std::vector<std::int32_t>& done) {
  const std::vector<std::int32_t> old = done_in_existing(file, spec);
  std::size_t lost = 0, old_done = 0, new_done = 0;
  for (std::size_t i = 0; i < old.size(); ++i) {
    old_done += old[i] != 0;
    lost += old[i] != 0 && (i >= done.size() || done[i] == 0);
  }
  if (lost == 0) return;
  for (const std::int32_t d : done) new_done += d != 0;
  throw SweepError(file.string() + ": kept: it holds " + std::to_string(old_done) + " of " +
                   std::to_string(spec.instances()) + " instances done, " + std::to_string(lost) +
                   " of which the journals no longer have (" + std::to_string(new_done) +
                   " found): a journal or shards/ folder was removed, replaced or damaged. "
                   "Restore it, or remove sweep.h5 to write the partial result");
}

// =======================================================================================
// sweep.h5

SweepAggregate aggregate_sweep(const SweepSpec& spec, const std::vector<InstanceResult>& results,
                               const std::vector<char>& done) {
  const std::size_t G = spec.grid_points();
  const auto M = static_cast<std::size_t>(spec.monte_carlo);
  const std::size_t I = G * M;
  if (results.size() != I || done.size() != I) {
    throw SweepError("internal error: result count does not match the sweep");
  }
  SweepAggregate a;
  InstanceColumns& c = a.instances;
  c.grid_index.resize(I);
  c.mc_index.resize(I);
  c.status.resize(I);
  c.slots.resize(I);
  c.done.resize(I);
  c.seed.resize(I);
  c.reason.resize(I);
  for (auto* v : {&c.r_min_bits, &c.energy_j, &c.wall_time_s, &c.flown_r_min_bits,
                  &c.flown_energy_j, &c.energy_error_j, &c.energy_error_rel})
    v->resize(I);
  std::size_t t_total = 0;
  for (std::size_t i = 0; i < I; ++i) {
    a.k_max =
        std::max(a.k_max, std::max(results[i].gn_bits.size(), results[i].gn_position_m.size() / 2));
    if (done[i]) t_total += results[i].served_gn.size();
  }
  for (std::size_t i = 0; i < I; ++i) {
    const InstanceResult& r = results[i];
    c.grid_index[i] = static_cast<std::int32_t>(i / M);
    c.mc_index[i] = static_cast<std::int32_t>(i % M);
    c.seed[i] = instance_seed(spec, c.mc_index[i]);
    c.done[i] = done[i] ? 1 : 0;
    a.n_done += done[i] != 0;
    if (!done[i]) {
      c.status[i] = -1;
      c.r_min_bits[i] = c.energy_j[i] = c.wall_time_s[i] = c.flown_r_min_bits[i] =
          c.flown_energy_j[i] = c.energy_error_j[i] = c.energy_error_rel[i] = kNaN;
      c.slots[i] = 0;
      continue;
    }
    c.status[i] = static_cast<std::int32_t>(r.status);
    c.reason[i] = r.reason;
    c.r_min_bits[i] = r.r_min_bits;
    c.energy_j[i] = r.energy_j;
    c.wall_time_s[i] = r.wall_time_s;
    c.slots[i] = r.slots;
    c.flown_r_min_bits[i] = r.flown_r_min_bits;
    c.flown_energy_j[i] = r.flown_energy_j;
    c.energy_error_j[i] = r.flown_energy_j - r.energy_j;
    c.energy_error_rel[i] = r.energy_j > 0.0 ? c.energy_error_j[i] / r.energy_j : kNaN;
    if (!std::isfinite(c.energy_error_rel[i])) c.energy_error_rel[i] = kNaN;  // a tiny plan
  }
  if (spec.record_gn_bits && a.k_max > 0) {
    c.gn_bits.assign(I * a.k_max, kNaN);
    for (std::size_t i = 0; i < I; ++i) {
      std::copy(results[i].gn_bits.begin(), results[i].gn_bits.end(),
                c.gn_bits.begin() + static_cast<std::ptrdiff_t>(i * a.k_max));
    }
  }
  if (spec.record_layout && a.k_max > 0) {
    c.gn_position_m.assign(I * a.k_max * 2, kNaN);
    for (std::size_t i = 0; i < I; ++i) {
      std::copy(results[i].gn_position_m.begin(), results[i].gn_position_m.end(),
                c.gn_position_m.begin() + static_cast<std::ptrdiff_t>(i * a.k_max * 2));
    }
  }
  if (spec.record_trajectory) {
    c.trajectory_offset.assign(I + 1, 0);
    c.trajectory_served_gn.reserve(t_total);
    c.trajectory_position_m.reserve(3 * t_total);
    for (std::size_t i = 0; i < I; ++i) {
      if (done[i]) {
        c.trajectory_served_gn.insert(c.trajectory_served_gn.end(), results[i].served_gn.begin(),
                                      results[i].served_gn.end());
        c.trajectory_position_m.insert(c.trajectory_position_m.end(),
                                       results[i].trajectory_m.begin(),
                                       results[i].trajectory_m.end());
      }
      c.trajectory_offset[i + 1] = static_cast<std::int32_t>(c.trajectory_served_gn.size());
    }
  }

  // Per grid point statistics.
  a.points.resize(G);
  for (std::size_t g = 0; g < G; ++g) {
    GridPointStats& p = a.points[g];
    std::vector<double> ok_r, ok_slots, ok_energy, walls, fr, er;
    std::size_t zero = 0;
    for (std::size_t m = 0; m < M; ++m) {
      const std::size_t i = g * M + m;
      if (!done[i]) continue;
      ++p.n_done;
      const InstanceResult& r = results[i];
      walls.push_back(r.wall_time_s);
      if (r.status == InstanceStatus::plan_error) {
        // The request cannot be met (a GN no position can serve, a battery too small for
        // one slot): nothing is delivered, so it enters the r_min statistics as 0.
        ++p.n_infeasible;
        ok_r.push_back(0.0);
        // Nothing planned, nothing flown: 0 in the flown statistics too, so that the planned
        // and flown means are over the same instances.
        if (spec.fly) fr.push_back(0.0);
        continue;
      }
      if (r.status != InstanceStatus::ok) {
        ++p.n_failed;  // no valid value: left out of the statistics, counted as outage
        continue;
      }
      ++p.n_ok;
      ok_r.push_back(r.r_min_bits);
      ok_slots.push_back(r.slots);
      ok_energy.push_back(r.energy_j);
      if (!(r.r_min_bits > 0.0)) ++zero;
      if (spec.fly) {
        fr.push_back(r.flown_r_min_bits);
        if (std::isfinite(c.energy_error_rel[i])) er.push_back(c.energy_error_rel[i]);
      }
    }
    p.outage_fraction = p.n_done > 0 ? static_cast<double>(zero + p.n_infeasible + p.n_failed) /
                                           static_cast<double>(p.n_done)
                                     : kNaN;
    p.r_min_bits = sample_stats(ok_r);
    p.slots_mean = sample_stats(ok_slots).mean;
    p.energy_j_mean = sample_stats(ok_energy).mean;
    p.wall_time_s_mean = sample_stats(walls).mean;
    p.flown_r_min_bits = sample_stats(fr);
    p.energy_error_rel_mean = sample_stats(er).mean;
    for (const double e : er) {
      p.energy_error_rel_max_abs = std::isnan(p.energy_error_rel_max_abs)
                                       ? std::abs(e)
                                       : std::max(p.energy_error_rel_max_abs, std::abs(e));
    }
  }
  return a;
}

void write_sweep_h5(const fs::path& file, const SweepSpec& spec,
                    const std::vector<InstanceResult>& results, const std::vector<char>& done) {
  write_sweep_h5(file, spec, aggregate_sweep(spec, results, done));
}

void write_sweep_h5(const fs::path& file, const SweepSpec& spec, const SweepAggregate& a) {
  const std::size_t G = spec.grid_points();
  const auto M = static_cast<std::size_t>(spec.monte_carlo);
  const std::size_t I = G * M;
  if (a.points.size() != G || a.instances.done.size() != I) {
    throw SweepError(file.string() + ": internal error: aggregate does not match the sweep");
  }
  std::vector<std::uint64_t> grid_dims;
  for (const std::size_t n : spec.shape()) grid_dims.push_back(n);
  if (grid_dims.empty()) grid_dims.push_back(1);
  const auto I64 = static_cast<std::uint64_t>(I);
  const InstanceColumns& c = a.instances;
  detail::refuse_losing_instances(file, spec, c.done);

  H5Writer w(file);
  w.attr("/", "skyrelay_version", std::string(version()));
  w.attr("/", "sweep_name", spec.name);
  w.attr("/", "sweep_source", spec.source);
  w.attr("/", "sweep_file", spec.text);
  w.attr("/", "sweep_hash", spec.hash());
  w.attr("/", "resolved", spec.resolved_yaml());
  w.attr("/", "base_scenario", spec.base_yaml);
  w.attr("/", "seed", std::to_string(spec.seed));
  w.attr("/", "monte_carlo", static_cast<std::int64_t>(M));
  w.attr("/", "grid_points", static_cast<std::int64_t>(G));
  w.attr("/", "instances", static_cast<std::int64_t>(I));
  w.attr("/", "done", static_cast<std::int64_t>(a.n_done));
  w.attr("/", "complete", static_cast<std::int64_t>(a.n_done == I));
  w.attr("/", "fly", static_cast<std::int64_t>(spec.fly));
  w.attr("/", "interval", std::string("student-t 95% two-sided of the mean"));
  w.attr(
      "/", "statistics",
      std::string(
          "per grid point over its Monte Carlo instances; r_min over ok instances "
          "(outages as 0) and plan_error instances (as 0: nothing delivered), flown r_min over the "
          "same instances; "
          "scenario_error and failed instances left out; outage_fraction = "
          "(r_min == 0, plan_error or failed) / done; seed of (g, m) = "
          "derive_seed(seed, m): common random numbers"));
  std::vector<std::string> axis_names;
  for (const auto& ax : spec.axes) axis_names.push_back(ax.name);
  w.attr("/", "axes", join(axis_names, "\n"));

  // Grid.
  std::vector<std::string> scale_paths;
  for (std::size_t d = 0; d < spec.axes.size(); ++d) {
    const SweepAxis& ax = spec.axes[d];
    const std::string p = "/grid/" + ax.name;
    const auto n = static_cast<std::uint64_t>(ax.labels.size());
    if (!ax.numeric.empty()) {
      w.write(p, ax.numeric, spec_of({n}, "1", "values of " + ax.name + " (units: see key name)"));
    } else {
      w.write_strings(p, ax.labels, spec_of({n}, "1", "labels of " + ax.name));
    }
    w.attr(p, "key", ax.name);
    w.attr(p, "axis", static_cast<std::int64_t>(d));
    if (ax.is_case) {
      std::vector<std::string> sets;
      for (const auto& ov : ax.overrides) sets.push_back(join(ov, "; "));
      w.write_strings("/grid/" + ax.name + ".set", sets,
                      spec_of({n}, "1", "scenario overrides of each case of " + ax.name));
    }
    scale_paths.push_back(p);
  }
  {
    const std::size_t D = spec.axes.size();
    std::vector<std::int32_t> point_index;
    std::vector<std::string> overrides;
    for (std::size_t g = 0; g < G; ++g) {
      for (const std::size_t i : spec.unravel(g))
        point_index.push_back(static_cast<std::int32_t>(i));
      overrides.push_back(join(spec.grid_overrides(g), "; "));
    }
    if (D > 0) {
      w.write("/grid/point_index", point_index,
              spec_of({G, D}, "1", "per-axis index of each grid point (row-major)"));
    }
    w.write_strings("/grid/overrides", overrides,
                    spec_of({G}, "1", "scenario overrides of each grid point"));
  }

  // Instances.
  w.write("/instances/grid_index", c.grid_index,
          spec_of({I64}, "1", "grid point g (i = g * M + m)"));
  w.write("/instances/mc_index", c.mc_index, spec_of({I64}, "1", "Monte Carlo index m"));
  w.write("/instances/seed", std::span<const std::uint64_t>(c.seed),
          spec_of({I64}, "1", "scenario seed = derive_seed(sweep seed, m)"));
  w.write("/instances/done", c.done, spec_of({I64}, "1", "1 if the instance finished"));
  w.write("/instances/status", c.status,
          spec_of({I64}, "1", "0 ok, 1 plan_error, 2 scenario_error, 3 failed, -1 not done"));
  w.write_strings("/instances/reason", c.reason,
                  spec_of({I64}, "1", "why it failed (empty if ok)"));
  w.write("/instances/r_min_bits", c.r_min_bits,
          result_spec({I64}, "bit", "planned min over GNs of bits"));
  w.write("/instances/slots", c.slots, result_spec({I64}, "1", "number of slots N"));
  w.write("/instances/energy_j", c.energy_j, result_spec({I64}, "J", "planned energy"));
  w.write("/instances/wall_time_s", c.wall_time_s,
          result_spec({I64}, "s", "wall time of the instance"));
  if (spec.fly) {
    w.write("/instances/flown_r_min_bits", c.flown_r_min_bits,
            result_spec({I64}, "bit", "flown r_min"));
    w.write("/instances/flown_energy_j", c.flown_energy_j, result_spec({I64}, "J", "flown energy"));
    w.write("/instances/energy_error_j", c.energy_error_j,
            result_spec({I64}, "J", "flown - planned energy"));
    w.write("/instances/energy_error_rel", c.energy_error_rel,
            result_spec({I64}, "1", "(flown - planned) / planned energy"));
  }
  if (!c.gn_bits.empty()) {
    w.write("/instances/gn_bits", c.gn_bits,
            result_spec({I64, a.k_max}, "bit", "planned bits per GN"));
  }
  if (!c.gn_position_m.empty()) {
    w.write(
        "/instances/gn_position_m", c.gn_position_m,
        result_spec({I64, a.k_max, 2}, "m", "GN positions (x, y), missing past the instance's K"));
  }
  if (spec.record_trajectory) {
    const auto rows = static_cast<std::uint64_t>(c.trajectory_served_gn.size());
    w.write("/instances/trajectory_offset", c.trajectory_offset,
            spec_of({I64 + 1}, "1", "rows of instance i: offset[i] .. offset[i + 1]"));
    w.write("/instances/trajectory_position_m", c.trajectory_position_m,
            spec_of({rows, 3}, "m", "plan waypoints q[n]"));
    w.write("/instances/trajectory_served_gn", c.trajectory_served_gn,
            spec_of({rows}, "1", "a[n], -1 idle"));
  }

  // Per grid point statistics, shaped like the grid.
  std::vector<std::string> stats_paths;
  const auto put = [&](const std::string& name, const auto& field, const char* units,
                       const char* desc) {
    using T = std::decay_t<decltype(field(a.points.front()))>;
    std::vector<T> v;
    v.reserve(G);
    for (const GridPointStats& p : a.points) v.push_back(field(p));
    const std::string path = "/stats/" + name;
    w.write(path, v,
            std::is_same_v<T, double> ? result_spec(grid_dims, units, desc)
                                      : spec_of(grid_dims, units, desc));
    stats_paths.push_back(path);
  };
  const auto i32 = [](std::size_t n) { return static_cast<std::int32_t>(n); };
  put(
      "n_done", [&](const GridPointStats& p) { return i32(p.n_done); }, "1", "finished instances");
  put(
      "n_ok", [&](const GridPointStats& p) { return i32(p.n_ok); }, "1", "instances that planned");
  put(
      "n_infeasible", [&](const GridPointStats& p) { return i32(p.n_infeasible); }, "1",
      "plan_error instances (r_min counted as 0)");
  put(
      "n_failed", [&](const GridPointStats& p) { return i32(p.n_failed); }, "1",
      "scenario_error or failed instances (see /instances/reason)");
  put(
      "outage_fraction", [](const GridPointStats& p) { return p.outage_fraction; }, "1",
      "share of done instances with r_min = 0, infeasible or failed");
  put(
      "r_min_bits_mean", [](const GridPointStats& p) { return p.r_min_bits.mean; }, "bit",
      "mean planned r_min over ok and infeasible (as 0) instances");
  put(
      "r_min_bits_std", [](const GridPointStats& p) { return p.r_min_bits.std; }, "bit",
      "sample standard deviation of r_min");
  put(
      "r_min_bits_ci_low", [](const GridPointStats& p) { return p.r_min_bits.ci_low; }, "bit",
      "95% Student-t interval of the mean, low");
  put(
      "r_min_bits_ci_high", [](const GridPointStats& p) { return p.r_min_bits.ci_high; }, "bit",
      "95% Student-t interval of the mean, high");
  put(
      "slots_mean", [](const GridPointStats& p) { return p.slots_mean; }, "1",
      "mean N over ok instances");
  put(
      "energy_j_mean", [](const GridPointStats& p) { return p.energy_j_mean; }, "J",
      "mean planned energy over ok instances");
  put(
      "wall_time_s_mean", [](const GridPointStats& p) { return p.wall_time_s_mean; }, "s",
      "mean wall time per instance");
  if (spec.fly) {
    put(
        "flown_r_min_bits_mean", [](const GridPointStats& p) { return p.flown_r_min_bits.mean; },
        "bit", "mean flown r_min over the instances of r_min_bits_mean (plan_error as 0)");
    put(
        "flown_r_min_bits_std", [](const GridPointStats& p) { return p.flown_r_min_bits.std; },
        "bit", "sample standard deviation of flown r_min");
    put(
        "flown_r_min_bits_ci_low",
        [](const GridPointStats& p) { return p.flown_r_min_bits.ci_low; }, "bit",
        "95% Student-t interval, low");
    put(
        "flown_r_min_bits_ci_high",
        [](const GridPointStats& p) { return p.flown_r_min_bits.ci_high; }, "bit",
        "95% Student-t interval, high");
    put(
        "energy_error_rel_mean", [](const GridPointStats& p) { return p.energy_error_rel_mean; },
        "1", "mean (flown - planned) / planned energy");
    put(
        "energy_error_rel_max_abs",
        [](const GridPointStats& p) { return p.energy_error_rel_max_abs; }, "1",
        "max |flown - planned| / planned energy");
  }
  for (const auto& p : stats_paths) {
    for (std::size_t d = 0; d < scale_paths.size(); ++d) {
      w.attach_scale(p, static_cast<unsigned>(d), scale_paths[d]);
    }
  }
  w.commit();
}

}  // namespace skyrelay::cosim
