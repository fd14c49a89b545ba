// The sweep engine: sweep files, instances, the worker pool, sweep.h5 (layout in sweep.hpp).

#include "skyrelay/cosim/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log.hpp"
#include "skyrelay/cosim/run.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "sweep_journal.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---------------------------------------------------------------------------------------
// Sweep file parsing.

int line_of(const YAML::Node& n) {
  return n.Mark().line + 1;
}

[[noreturn]] void fail_at(const std::string& file, const YAML::Node& n, const std::string& what) {
  const int line = n.IsDefined() ? line_of(n) : 0;
  throw SweepError(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

/// A YAML value as one-line flow text, as `--set key=<text>` expects it.
std::string flow_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

std::optional<double> as_number(const std::string& text) {
  double v = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  const auto res = std::from_chars(first, last, v);
  if (res.ec != std::errc() || res.ptr != last || first == last) return std::nullopt;
  return v;
}

/// Shortest fixed-notation text of v, so integer keys get "600", never "6e+02".
std::string number_text(double v) {
  // Snap accumulated range steps (0.1 * 3) to 12 significant digits first.
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  const double snapped = std::strtod(buf, nullptr);
  const auto res = std::abs(snapped) < 1e15
                       ? std::to_chars(buf, buf + sizeof buf, snapped, std::chars_format::fixed)
                       : std::to_chars(buf, buf + sizeof buf, snapped);
  return std::string(buf, res.ptr);
}

SweepAxis parse_axis(const std::string& file, const std::string& name, const YAML::Node& v) {
  SweepAxis axis;
  axis.name = name;
  if (v.IsSequence()) {
    if (v.size() == 0) fail_at(file, v, "grid." + name + ": expected at least one value");
    const bool cases = v[0].IsMap();
    axis.is_case = cases;
    for (const auto& item : v) {
      if (cases != item.IsMap()) {
        fail_at(file, item, "grid." + name + ": mix of values and case maps");
      }
      if (!cases) {
        if (!item.IsScalar()) {
          fail_at(file, item, "grid." + name + ": expected a scalar value, got a list");
        }
        axis.labels.push_back(item.Scalar());
        axis.overrides.push_back({name + "=" + item.Scalar()});
        continue;
      }
      std::string label;
      std::vector<std::string> ov;
      for (const auto& kv : item) {
        const std::string k = kv.first.Scalar();
        if (k == "label") {
          label = flow_text(kv.second);
        } else {
          ov.push_back(k + "=" + flow_text(kv.second));
        }
      }
      if (ov.empty()) fail_at(file, item, "grid." + name + ": a case needs at least one key");
      if (label.empty()) {
        for (const auto& o : ov) label += (label.empty() ? "" : ",") + o;
      }
      axis.labels.push_back(label);
      axis.overrides.push_back(std::move(ov));
    }
  } else if (v.IsMap()) {
    const auto get = [&](const char* k) {
      const YAML::Node n = v[k];
      if (!n.IsDefined() || !n.IsScalar()) {
        fail_at(file, v, "grid." + name + ": a range needs start, stop and step");
      }
      const auto d = as_number(n.Scalar());
      if (!d) fail_at(file, n, "grid." + name + "." + k + ": expected a number");
      return *d;
    };
    for (const auto& kv : v) {
      const std::string k = kv.first.Scalar();
      if (k != "start" && k != "stop" && k != "step") {
        fail_at(file, kv.first,
                "grid." + name + ": unknown range key '" + k + "' (expected start, stop, step)");
      }
    }
    const double start = get("start"), stop = get("stop"), step = get("step");
    if (!(step != 0.0) || (stop - start) / step < 0.0) {
      fail_at(file, v, "grid." + name + ": step must be non-zero and lead from start to stop");
    }
    const auto count = static_cast<long>(std::floor((stop - start) / step + 1e-9)) + 1;
    if (count > 1000000) fail_at(file, v, "grid." + name + ": more than 10^6 values");
    for (long i = 0; i < count; ++i) {
      const std::string t = number_text(start + static_cast<double>(i) * step);
      axis.labels.push_back(t);
      axis.overrides.push_back({name + "=" + t});
    }
  } else {
    fail_at(file, v, "grid." + name + ": expected a list of values or {start, stop, step}");
  }
  axis.numeric.clear();
  if (!axis.is_case) {
    for (const auto& l : axis.labels) {
      const auto d = as_number(l);
      if (!d) {
        axis.numeric.clear();
        break;
      }
      axis.numeric.push_back(*d);
    }
  }
  return axis;
}

std::string read_text(const fs::path& p, const std::string& what) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw SweepError(p.string() + ": cannot read " + what);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string resolved(const SweepSpec& s, bool with_mc) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "base" << YAML::Value << s.base;
  e << YAML::Key << "seed" << YAML::Value << s.seed;
  if (with_mc) e << YAML::Key << "monte_carlo" << YAML::Value << s.monte_carlo;
  e << YAML::Key << "fly" << YAML::Value << s.fly;
  e << YAML::Key << "record" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  if (s.record_gn_bits) e << "gn_bits";
  if (s.record_layout) e << "layout";
  if (s.record_trajectory) e << "trajectory";
  e << YAML::EndSeq;
  e << YAML::Key << "overrides" << YAML::Value << YAML::BeginSeq;
  for (const auto& o : s.overrides) e << o;
  e << YAML::EndSeq;
  e << YAML::Key << "grid" << YAML::Value << YAML::BeginSeq;
  for (const auto& a : s.axes) {
    e << YAML::BeginMap << YAML::Key << "axis" << YAML::Value << a.name;
    e << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
    for (std::size_t i = 0; i < a.labels.size(); ++i) {
      e << YAML::BeginMap << YAML::Key << "label" << YAML::Value << a.labels[i];
      e << YAML::Key << "set" << YAML::Value << YAML::Flow << a.overrides[i] << YAML::EndMap;
    }
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

// ---------------------------------------------------------------------------------------
// sweep.h5.

DatasetSpec spec_of(std::vector<std::uint64_t> dims, std::string units, std::string description) {
  DatasetSpec s;
  s.dims = std::move(dims);
  s.units = std::move(units);
  s.description = std::move(description);
  return s;
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : sep) + x;
  return out;
}

}  // namespace

// =======================================================================================
// SweepSpec

std::vector<std::size_t> SweepSpec::shape() const {
  std::vector<std::size_t> s;
  for (const auto& a : axes) s.push_back(a.labels.size());
  return s;
}

std::size_t SweepSpec::grid_points() const {
  std::size_t g = 1;
  for (const auto& a : axes) g *= a.labels.size();
  return g;
}

std::vector<std::size_t> SweepSpec::unravel(std::size_t grid_index) const {
  std::vector<std::size_t> idx(axes.size());
  for (std::size_t d = axes.size(); d-- > 0;) {
    const std::size_t n = axes[d].labels.size();
    idx[d] = grid_index % n;
    grid_index /= n;
  }
  return idx;
}

std::vector<std::string> SweepSpec::grid_overrides(std::size_t grid_index) const {
  std::vector<std::string> out;
  const auto idx = unravel(grid_index);
  for (std::size_t d = 0; d < axes.size(); ++d) {
    const auto& ov = axes[d].overrides[idx[d]];
    out.insert(out.end(), ov.begin(), ov.end());
  }
  return out;
}

std::string SweepSpec::hash() const {
  const std::string identity = resolved(*this, false) + "\n--- base scenario\n" + base_yaml;
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(detail::fnv1a64(identity)));
  return buf;
}

std::string SweepSpec::resolved_yaml() const {
  return resolved(*this, true);
}

SweepSpec parse_sweep(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw SweepError(file + ":" + std::to_string(e.mark.line + 1) +
                     ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw SweepError(file + ": expected a map of sweep keys");
  SweepSpec s;
  s.source = file;
  s.text = text;
  s.name = fs::path(file).stem().string();
  s.base = "default";
  static const std::set<std::string> known{"name", "description", "base", "scenario", "monte_carlo",
                                           "seed", "fly",         "grid", "record",   "plot"};
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    if (known.count(k) == 0) {
      fail_at(file, kv.first,
              "unknown sweep key '" + k +
                  "' (known: name, description, base, scenario, monte_carlo, seed, fly, grid, "
                  "record, plot)");
    }
  }
  try {
    if (root["name"]) s.name = root["name"].as<std::string>();
    if (root["monte_carlo"]) s.monte_carlo = root["monte_carlo"].as<int>();
    if (root["seed"]) s.seed = root["seed"].as<std::uint64_t>();
    if (root["fly"]) s.fly = root["fly"].as<bool>();
  } catch (const YAML::Exception& e) {
    throw SweepError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (s.monte_carlo < 1) fail_at(file, root["monte_carlo"], "monte_carlo: expected >= 1");

  if (const YAML::Node b = root["base"]; b) {
    if (!b.IsScalar()) fail_at(file, b, "base: expected `default` or a scenario path");
    if (b.Scalar() != "default") {
      const fs::path p = fs::path(file).parent_path() / b.Scalar();
      s.base = p.lexically_normal().string();
      s.base_yaml = read_text(p, "base scenario (base: at " + file + ")");
    }
  }
  if (s.base == "default") s.base_yaml = scenarios::default_scenario_yaml();

  if (const YAML::Node sc = root["scenario"]; sc) {
    if (!sc.IsMap()) fail_at(file, sc, "scenario: expected a map of scenario keys");
    for (const auto& kv : sc) s.overrides.push_back(kv.first.Scalar() + "=" + flow_text(kv.second));
  }
  if (const YAML::Node g = root["grid"]; g) {
    if (!g.IsMap()) fail_at(file, g, "grid: expected a map of key: values");
    for (const auto& kv : g) s.axes.push_back(parse_axis(file, kv.first.Scalar(), kv.second));
  }
  if (const YAML::Node r = root["record"]; r) {
    if (!r.IsSequence()) fail_at(file, r, "record: expected a list (gn_bits, layout, trajectory)");
    for (const auto& item : r) {
      const std::string v = item.Scalar();
      if (v == "gn_bits") {
        s.record_gn_bits = true;
      } else if (v == "layout") {
        s.record_layout = true;
      } else if (v == "trajectory") {
        s.record_trajectory = true;
      } else {
        fail_at(file, item, "record: unknown item '" + v + "' (gn_bits, layout, trajectory)");
      }
    }
  }
  if (s.grid_points() * static_cast<std::size_t>(s.monte_carlo) > (std::size_t{1} << 31)) {
    throw SweepError(file + ": more than 2^31 instances");
  }
  // The base with its overrides must be a valid scenario on its own; grid points are
  // checked when they run (an invalid one is recorded, not fatal).
  try {
    (void)scenarios::load_scenario(s.base_yaml, s.base, s.overrides);
  } catch (const scenarios::ScenarioError& e) {
    throw SweepError(file + ": scenario (base " + s.base + " with scenario:): " + e.what());
  }
  return s;
}

SweepSpec load_sweep_file(const fs::path& file) {
  return parse_sweep(read_text(file, "sweep file"), file.string());
}

void add_overrides(SweepSpec& spec, const std::vector<std::string>& sets) {
  spec.overrides.insert(spec.overrides.end(), sets.begin(), sets.end());
  try {
    (void)scenarios::load_scenario(spec.base_yaml, spec.base, spec.overrides);
  } catch (const scenarios::ScenarioError& e) {
    throw SweepError(spec.source + ": scenario with --set: " + e.what());
  }
}

std::uint64_t instance_seed(const SweepSpec& spec, int mc_index) {
  return derive_seed(spec.seed, static_cast<std::uint64_t>(mc_index));
}

scenarios::Scenario instance_scenario(const SweepSpec& spec, std::size_t grid_index, int mc_index) {
  std::vector<std::string> ov = spec.overrides;
  const auto grid = spec.grid_overrides(grid_index);
  ov.insert(ov.end(), grid.begin(), grid.end());
  ov.push_back("seed=" + std::to_string(instance_seed(spec, mc_index)));
  return scenarios::load_scenario(spec.base_yaml, spec.base, ov);
}

const char* to_string(InstanceStatus s) {
  switch (s) {
    case InstanceStatus::ok:
      return "ok";
    case InstanceStatus::plan_error:
      return "plan_error";
    case InstanceStatus::scenario_error:
      return "scenario_error";
    case InstanceStatus::failed:
      return "failed";
  }
  return "?";
}

// =======================================================================================
// One instance.

InstanceResult run_instance(const SweepSpec& spec, std::size_t grid_index, int mc_index) {
  InstanceResult r;
  r.grid_index = static_cast<std::int32_t>(grid_index);
  r.mc_index = mc_index;
  r.seed = instance_seed(spec, mc_index);
  const auto t0 = Clock::now();
  try {
    scenarios::Scenario s;
    try {
      s = instance_scenario(spec, grid_index, mc_index);
    } catch (const scenarios::ScenarioError& e) {
      r.status = InstanceStatus::scenario_error;
      r.reason = e.what();
      r.wall_time_s = seconds_since(t0);
      return r;
    }
    if (spec.record_layout) {
      for (const auto& p : s.ground_nodes.positions_m) {
        r.gn_position_m.push_back(p.x());
        r.gn_position_m.push_back(p.y());
      }
    }
    planner::Plan plan;
    if (spec.fly) {
      RunRecord rec = run(s);
      r.flown_r_min_bits = rec.flown_r_min_bits;
      r.flown_energy_j = rec.flown_energy_j;
      plan = std::move(rec.plan);
    } else {
      plan = planner::make_plan(scenarios::planner_problem(s), scenarios::planner_options(s));
    }
    r.r_min_bits = plan.summary.r_min_bits;
    r.slots = plan.summary.slots;
    r.energy_j = plan.summary.energy_j;
    if (spec.record_gn_bits) r.gn_bits.assign(plan.gn_bits.begin(), plan.gn_bits.end());
    if (spec.record_trajectory) {
      for (const auto& q : plan.position_m)
        r.trajectory_m.insert(r.trajectory_m.end(), {q.x(), q.y(), q.z()});
      r.served_gn.assign(plan.served_gn.begin(), plan.served_gn.end());
    }
  } catch (const planner::PlanError& e) {
    r.status = InstanceStatus::plan_error;
    r.reason = e.what();
  } catch (const scenarios::ScenarioError& e) {  // e.g. run()'s step/slot check
    r.status = InstanceStatus::scenario_error;
    r.reason = e.what();
  } catch (const std::exception& e) {
    r.status = InstanceStatus::failed;
    r.reason = e.what();
  } catch (...) {
    r.status = InstanceStatus::failed;
    r.reason = "unknown exception";
  }
  if (r.status != InstanceStatus::ok) {
    r.r_min_bits = 0.0;
    r.slots = 0;
    r.energy_j = 0.0;
    r.gn_bits.clear();
    r.trajectory_m.clear();
    r.served_gn.clear();
  }
  r.wall_time_s = seconds_since(t0);
  return r;
}

// =======================================================================================
// sweep.h5

void write_sweep_h5(const fs::path& file, const SweepSpec& spec,
                    const std::vector<InstanceResult>& results, const std::vector<char>& done) {
  const std::size_t G = spec.grid_points();
  const auto M = static_cast<std::size_t>(spec.monte_carlo);
  const std::size_t I = G * M;
  if (results.size() != I || done.size() != I) {
    throw SweepError(file.string() + ": internal error: result count does not match the sweep");
  }
  std::vector<std::uint64_t> grid_dims;
  for (const std::size_t n : spec.shape()) grid_dims.push_back(n);
  if (grid_dims.empty()) grid_dims.push_back(1);
  const auto I64 = static_cast<std::uint64_t>(I);

  H5Writer w(file);
  std::size_t n_done = 0;
  for (const char d : done) n_done += d != 0;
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
  w.attr("/", "done", static_cast<std::int64_t>(n_done));
  w.attr("/", "complete", static_cast<std::int64_t>(n_done == I));
  w.attr("/", "fly", static_cast<std::int64_t>(spec.fly));
  w.attr("/", "interval", std::string("student-t 95% two-sided of the mean"));
  w.attr("/", "statistics",
         std::string("per grid point over its Monte Carlo instances; r_min over ok instances "
                     "(outages as 0) and plan_error instances (as 0: nothing delivered); "
                     "scenario_error and failed instances left out; outage_fraction = "
                     "(r_min == 0, plan_error or failed) / done; seed of (g, m) = "
                     "derive_seed(seed, m): common random numbers"));
  std::vector<std::string> axis_names;
  for (const auto& a : spec.axes) axis_names.push_back(a.name);
  w.attr("/", "axes", join(axis_names, "\n"));

  // Grid.
  std::vector<std::string> scale_paths;
  for (std::size_t d = 0; d < spec.axes.size(); ++d) {
    const SweepAxis& a = spec.axes[d];
    const std::string p = "/grid/" + a.name;
    const auto n = static_cast<std::uint64_t>(a.labels.size());
    if (!a.numeric.empty()) {
      w.write(p, a.numeric, spec_of({n}, "1", "values of " + a.name + " (units: see key name)"));
    } else {
      w.write_strings(p, a.labels, spec_of({n}, "1", "labels of " + a.name));
    }
    w.attr(p, "key", a.name);
    w.attr(p, "axis", static_cast<std::int64_t>(d));
    if (a.is_case) {
      std::vector<std::string> sets;
      for (const auto& ov : a.overrides) sets.push_back(join(ov, "; "));
      w.write_strings("/grid/" + a.name + ".set", sets,
                      spec_of({n}, "1", "scenario overrides of each case of " + a.name));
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
  std::vector<std::int32_t> grid_index(I), mc_index(I), status(I), slots(I), done_i(I);
  std::vector<std::uint64_t> seed(I);
  std::vector<std::string> reason(I);
  std::vector<double> r_min(I), energy(I), wall(I), flown_r(I), flown_e(I), err_j(I), err_rel(I);
  std::size_t k_max = 0, t_total = 0;
  for (std::size_t i = 0; i < I; ++i) {
    k_max =
        std::max(k_max, std::max(results[i].gn_bits.size(), results[i].gn_position_m.size() / 2));
    if (done[i]) t_total += results[i].served_gn.size();
  }
  for (std::size_t i = 0; i < I; ++i) {
    const InstanceResult& r = results[i];
    grid_index[i] = static_cast<std::int32_t>(i / M);
    mc_index[i] = static_cast<std::int32_t>(i % M);
    seed[i] = instance_seed(spec, mc_index[i]);
    done_i[i] = done[i] ? 1 : 0;
    if (!done[i]) {
      status[i] = -1;
      r_min[i] = energy[i] = wall[i] = flown_r[i] = flown_e[i] = err_j[i] = err_rel[i] = kNaN;
      slots[i] = 0;
      continue;
    }
    status[i] = static_cast<std::int32_t>(r.status);
    reason[i] = r.reason;
    r_min[i] = r.r_min_bits;
    energy[i] = r.energy_j;
    wall[i] = r.wall_time_s;
    slots[i] = r.slots;
    flown_r[i] = r.flown_r_min_bits;
    flown_e[i] = r.flown_energy_j;
    err_j[i] = r.flown_energy_j - r.energy_j;
    err_rel[i] = r.energy_j > 0.0 ? err_j[i] / r.energy_j : kNaN;
  }
  w.write("/instances/grid_index", grid_index, spec_of({I64}, "1", "grid point g (i = g * M + m)"));
  w.write("/instances/mc_index", mc_index, spec_of({I64}, "1", "Monte Carlo index m"));
  w.write("/instances/seed", std::span<const std::uint64_t>(seed),
          spec_of({I64}, "1", "scenario seed = derive_seed(sweep seed, m)"));
  w.write("/instances/done", done_i, spec_of({I64}, "1", "1 if the instance finished"));
  w.write("/instances/status", status,
          spec_of({I64}, "1", "0 ok, 1 plan_error, 2 scenario_error, 3 failed, -1 not done"));
  w.write_strings("/instances/reason", reason, spec_of({I64}, "1", "why it failed (empty if ok)"));
  w.write("/instances/r_min_bits", r_min, spec_of({I64}, "bit", "planned min over GNs of bits"));
  w.write("/instances/slots", slots, spec_of({I64}, "1", "number of slots N"));
  w.write("/instances/energy_j", energy, spec_of({I64}, "J", "planned energy"));
  w.write("/instances/wall_time_s", wall, spec_of({I64}, "s", "wall time of the instance"));
  if (spec.fly) {
    w.write("/instances/flown_r_min_bits", flown_r, spec_of({I64}, "bit", "flown r_min"));
    w.write("/instances/flown_energy_j", flown_e, spec_of({I64}, "J", "flown energy"));
    w.write("/instances/energy_error_j", err_j, spec_of({I64}, "J", "flown - planned energy"));
    w.write("/instances/energy_error_rel", err_rel,
            spec_of({I64}, "1", "(flown - planned) / planned energy"));
  }
  if (spec.record_gn_bits && k_max > 0) {
    std::vector<double> bits(I * k_max, kNaN);
    for (std::size_t i = 0; i < I; ++i) {
      std::copy(results[i].gn_bits.begin(), results[i].gn_bits.end(), bits.begin() + i * k_max);
    }
    w.write("/instances/gn_bits", bits, spec_of({I64, k_max}, "bit", "planned bits per GN"));
  }
  if (spec.record_layout && k_max > 0) {
    std::vector<double> pos(I * k_max * 2, kNaN);
    for (std::size_t i = 0; i < I; ++i) {
      std::copy(results[i].gn_position_m.begin(), results[i].gn_position_m.end(),
                pos.begin() + i * k_max * 2);
    }
    w.write("/instances/gn_position_m", pos,
            spec_of({I64, k_max, 2}, "m", "GN positions (x, y), NaN-padded"));
  }
  if (spec.record_trajectory) {
    std::vector<std::int32_t> offset(I + 1, 0), served;
    std::vector<double> pos;
    served.reserve(t_total);
    pos.reserve(3 * t_total);
    for (std::size_t i = 0; i < I; ++i) {
      if (done[i]) {
        served.insert(served.end(), results[i].served_gn.begin(), results[i].served_gn.end());
        pos.insert(pos.end(), results[i].trajectory_m.begin(), results[i].trajectory_m.end());
      }
      offset[i + 1] = static_cast<std::int32_t>(served.size());
    }
    w.write("/instances/trajectory_offset", offset,
            spec_of({I64 + 1}, "1", "rows of instance i: offset[i] .. offset[i + 1]"));
    w.write("/instances/trajectory_position_m", pos,
            spec_of({static_cast<std::uint64_t>(served.size()), 3}, "m", "plan waypoints q[n]"));
    w.write("/instances/trajectory_served_gn", served,
            spec_of({static_cast<std::uint64_t>(served.size())}, "1", "a[n], -1 idle"));
  }

  // Per grid point statistics.
  std::vector<std::int32_t> s_done(G), s_ok(G), s_infeasible(G), s_failed(G);
  std::vector<double> outage(G), mean(G), sd(G), lo(G), hi(G), slots_mean(G), energy_mean(G),
      wall_mean(G), f_mean(G), f_sd(G), f_lo(G), f_hi(G), e_mean(G), e_max(G);
  for (std::size_t g = 0; g < G; ++g) {
    std::vector<double> ok_r, ok_slots, ok_energy, walls, fr, er;
    std::size_t zero = 0, infeasible = 0, failed = 0, nd = 0;
    for (std::size_t m = 0; m < M; ++m) {
      const std::size_t i = g * M + m;
      if (!done[i]) continue;
      ++nd;
      const InstanceResult& r = results[i];
      walls.push_back(r.wall_time_s);
      if (r.status == InstanceStatus::plan_error) {
        // The request cannot be met (a GN no position can serve, a battery too small for
        // one slot): nothing is delivered, so it enters the r_min statistics as 0.
        ++infeasible;
        ok_r.push_back(0.0);
        continue;
      }
      if (r.status != InstanceStatus::ok) {
        ++failed;  // no valid value: left out of the statistics, counted as outage
        continue;
      }
      ok_r.push_back(r.r_min_bits);
      ok_slots.push_back(r.slots);
      ok_energy.push_back(r.energy_j);
      if (!(r.r_min_bits > 0.0)) ++zero;
      if (spec.fly) {
        fr.push_back(r.flown_r_min_bits);
        if (std::isfinite(err_rel[i])) er.push_back(err_rel[i]);
      }
    }
    s_done[g] = static_cast<std::int32_t>(nd);
    s_ok[g] = static_cast<std::int32_t>(ok_r.size() - infeasible);
    s_infeasible[g] = static_cast<std::int32_t>(infeasible);
    s_failed[g] = static_cast<std::int32_t>(failed);
    outage[g] =
        nd > 0 ? static_cast<double>(zero + infeasible + failed) / static_cast<double>(nd) : kNaN;
    const SampleStats st = sample_stats(ok_r);
    mean[g] = st.mean;
    sd[g] = st.std;
    lo[g] = st.ci_low;
    hi[g] = st.ci_high;
    slots_mean[g] = sample_stats(ok_slots).mean;
    energy_mean[g] = sample_stats(ok_energy).mean;
    wall_mean[g] = sample_stats(walls).mean;
    const SampleStats fst = sample_stats(fr);
    f_mean[g] = fst.mean;
    f_sd[g] = fst.std;
    f_lo[g] = fst.ci_low;
    f_hi[g] = fst.ci_high;
    e_mean[g] = sample_stats(er).mean;
    e_max[g] = kNaN;
    for (const double e : er)
      e_max[g] = std::isnan(e_max[g]) ? std::abs(e) : std::max(e_max[g], std::abs(e));
  }
  std::vector<std::string> stats_paths;
  const auto put = [&](const std::string& name, const auto& v, const char* units,
                       const char* desc) {
    const std::string p = "/stats/" + name;
    w.write(p, v, spec_of(grid_dims, units, desc));
    stats_paths.push_back(p);
  };
  put("n_done", s_done, "1", "finished instances");
  put("n_ok", s_ok, "1", "instances that planned");
  put("n_infeasible", s_infeasible, "1", "plan_error instances (r_min counted as 0)");
  put("n_failed", s_failed, "1", "scenario_error or failed instances (see /instances/reason)");
  put("outage_fraction", outage, "1",
      "share of done instances with r_min = 0, infeasible or failed");
  put("r_min_bits_mean", mean, "bit", "mean planned r_min over ok and infeasible (as 0) instances");
  put("r_min_bits_std", sd, "bit", "sample standard deviation of r_min");
  put("r_min_bits_ci_low", lo, "bit", "95% Student-t interval of the mean, low");
  put("r_min_bits_ci_high", hi, "bit", "95% Student-t interval of the mean, high");
  put("slots_mean", slots_mean, "1", "mean N over ok instances");
  put("energy_j_mean", energy_mean, "J", "mean planned energy over ok instances");
  put("wall_time_s_mean", wall_mean, "s", "mean wall time per instance");
  if (spec.fly) {
    put("flown_r_min_bits_mean", f_mean, "bit", "mean flown r_min over ok instances");
    put("flown_r_min_bits_std", f_sd, "bit", "sample standard deviation of flown r_min");
    put("flown_r_min_bits_ci_low", f_lo, "bit", "95% Student-t interval, low");
    put("flown_r_min_bits_ci_high", f_hi, "bit", "95% Student-t interval, high");
    put("energy_error_rel_mean", e_mean, "1", "mean (flown - planned) / planned energy");
    put("energy_error_rel_max_abs", e_max, "1", "max |flown - planned| / planned energy");
  }
  for (const auto& p : stats_paths) {
    for (std::size_t d = 0; d < scale_paths.size(); ++d) {
      w.attach_scale(p, static_cast<unsigned>(d), scale_paths[d]);
    }
  }
  w.commit();
}

// =======================================================================================
// The pool.

SweepOutcome run_sweep(const SweepSpec& spec, const fs::path& out_dir,
                       const SweepOptions& options) {
  const auto t0 = Clock::now();
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw SweepError(out_dir.string() + ": cannot create output folder: " + ec.message());

  SweepOutcome out;
  out.h5_path = out_dir / "sweep.h5";
  out.journal_path = out_dir / "journal.txt";
  const std::size_t G = spec.grid_points();
  const auto M = static_cast<std::size_t>(spec.monte_carlo);
  const std::size_t I = G * M;
  out.total = I;

  std::vector<InstanceResult> journalled;
  detail::Journal journal(out.journal_path, spec.hash(), spec.name, journalled);
  std::vector<InstanceResult> results(I);
  std::vector<char> done(I, 0);
  std::size_t failed = 0;
  for (auto& r : journalled) {
    // Records beyond this run's grid or Monte Carlo count (an earlier, larger --mc) are
    // kept in the journal but not used.
    if (r.grid_index < 0 || static_cast<std::size_t>(r.grid_index) >= G || r.mc_index < 0 ||
        static_cast<std::size_t>(r.mc_index) >= M) {
      continue;
    }
    const std::size_t i =
        static_cast<std::size_t>(r.grid_index) * M + static_cast<std::size_t>(r.mc_index);
    if (done[i] || r.seed != instance_seed(spec, r.mc_index)) continue;
    failed += r.status != InstanceStatus::ok;
    results[i] = std::move(r);
    done[i] = 1;
    ++out.resumed;
  }
  journalled.clear();

  // Monte Carlo index outermost: a partial sweep covers the whole grid with fewer
  // layouts, so interrupted curves are still curves.
  std::vector<std::size_t> pending;
  pending.reserve(I - out.resumed);
  for (std::size_t m = 0; m < M; ++m) {
    for (std::size_t g = 0; g < G; ++g) {
      if (!done[g * M + m]) pending.push_back(g * M + m);
    }
  }

  std::size_t jobs = options.jobs > 0 ? static_cast<std::size_t>(options.jobs)
                                      : std::max(1u, std::thread::hardware_concurrency());
  jobs = std::max<std::size_t>(1, std::min(jobs, pending.size()));

  std::mutex mu;
  std::condition_variable cv;
  std::atomic<std::size_t> next{0};
  std::atomic<long> started{0};
  std::atomic<bool> stop{false};
  std::size_t finished_workers = 0, run_count = 0;
  std::exception_ptr error;

  const auto stopping = [&] {
    return stop.load() || (options.cancel != nullptr && options.cancel->load());
  };
  const auto worker = [&] {
    for (;;) {
      if (stopping()) break;
      if (options.max_new_instances >= 0 && started.fetch_add(1) >= options.max_new_instances)
        break;
      const std::size_t j = next.fetch_add(1);
      if (j >= pending.size()) break;
      const std::size_t i = pending[j];
      InstanceResult r = run_instance(spec, i / M, static_cast<int>(i % M));
      std::lock_guard lock(mu);
      try {
        journal.append(r);
      } catch (...) {
        if (!error) error = std::current_exception();
        stop = true;
        break;
      }
      failed += r.status != InstanceStatus::ok;
      results[i] = std::move(r);
      done[i] = 1;
      ++run_count;
      cv.notify_one();
    }
    std::lock_guard lock(mu);
    ++finished_workers;
    cv.notify_one();
  };

  std::vector<std::thread> threads;
  if (!pending.empty()) {
    for (std::size_t t = 0; t < jobs; ++t) threads.emplace_back(worker);
  }
  const auto report = [&](bool final_call) {
    if (!options.progress) return;
    SweepProgress p;
    p.total = I;
    p.resumed = out.resumed;
    p.done = out.resumed + run_count;
    p.failed = failed;
    p.elapsed_s = seconds_since(t0);
    p.rate_per_s = p.elapsed_s > 0.0 ? static_cast<double>(run_count) / p.elapsed_s : 0.0;
    p.eta_s = p.rate_per_s > 0.0 ? static_cast<double>(I - p.done) / p.rate_per_s : kNaN;
    p.final = final_call;
    options.progress(p);
  };
  auto last_checkpoint = Clock::now();
  {
    std::unique_lock lock(mu);
    while (finished_workers < threads.size()) {
      cv.wait_for(lock, std::chrono::duration<double>(options.progress_interval_s));
      report(false);
      if (seconds_since(last_checkpoint) >= options.checkpoint_interval_s &&
          finished_workers < threads.size()) {
        // Copy under the lock, write outside it: workers keep going during the write.
        const std::vector<InstanceResult> snapshot = results;
        const std::vector<char> snapshot_done = done;
        lock.unlock();
        try {
          write_sweep_h5(out.h5_path, spec, snapshot, snapshot_done);
        } catch (...) {
          lock.lock();
          if (!error) error = std::current_exception();
          stop = true;
          continue;
        }
        lock.lock();
        last_checkpoint = Clock::now();
      }
    }
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);

  write_sweep_h5(out.h5_path, spec, results, done);
  out.run = run_count;
  out.failed = failed;
  out.complete = out.resumed + run_count == I;
  out.wall_time_s = seconds_since(t0);
  report(true);
  return out;
}

// =======================================================================================
// Progress on stderr.

std::function<void(const SweepProgress&)> stderr_progress(bool terminal, double line_interval_s) {
  auto last = std::make_shared<Clock::time_point>(Clock::now());
  auto printed_any = std::make_shared<bool>(false);
  return [terminal, line_interval_s, last, printed_any](const SweepProgress& p) {
    const auto fmt_time = [](double s) {
      if (!std::isfinite(s)) return std::string("?");
      const long t = std::lround(s);
      char buf[32];
      if (t >= 3600) {
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
      } else {
        std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
      }
      return std::string(buf);
    };
    const double frac =
        p.total > 0 ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
    char line[256];
    if (terminal) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(frac * kWidth);
      std::string bar(static_cast<std::size_t>(filled), '#');
      bar.resize(kWidth, '.');
      std::snprintf(line, sizeof line, "\r[%s] %zu/%zu %5.1f%%  %.1f/s  ETA %s  failed %zu\033[K",
                    bar.c_str(), p.done, p.total, 100.0 * frac, p.rate_per_s,
                    fmt_time(p.eta_s).c_str(), p.failed);
      std::fputs(line, stderr);
      if (p.final) std::fputs("\n", stderr);
      std::fflush(stderr);
      return;
    }
    if (!p.final && *printed_any &&
        std::chrono::duration<double>(Clock::now() - *last).count() < line_interval_s) {
      return;
    }
    *last = Clock::now();
    *printed_any = true;
    std::snprintf(line, sizeof line,
                  "skyrelay sweep: %zu/%zu (%.1f%%), %.1f instances/s, ETA %s, failed %zu%s\n",
                  p.done, p.total, 100.0 * frac, p.rate_per_s, fmt_time(p.eta_s).c_str(), p.failed,
                  p.final ? " (done)" : "");
    std::fputs(line, stderr);
    std::fflush(stderr);
  };
}

}  // namespace skyrelay::cosim
