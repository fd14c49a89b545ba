// The sweep engine: sweep files, instances, the worker pool, sweep.h5 (layout in sweep.hpp).

#include "skyrelay/cosim/sweep.hpp"

#include <unistd.h>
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
#include "sweep_files.hpp"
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

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : sep) + x;
  return out;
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

/// Every problem found in a sweep file, thrown together (one per line) so a user fixes
/// the file in one pass.
class Problems {
 public:
  void add(std::string message) { lines_.push_back(std::move(message)); }
  bool empty() const { return lines_.empty(); }
  void throw_if_any() const {
    if (lines_.empty()) return;
    std::string all;
    for (const auto& l : lines_) all += (all.empty() ? "" : "\n") + l;
    throw SweepError(all);
  }

 private:
  std::vector<std::string> lines_;
};

std::string where(const std::string& file, int line) {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

std::string where(const std::string& file, const YAML::Node& n) {
  return where(file, n.IsDefined() ? line_of(n) : 0);
}

/// Keys seen in one YAML map, for duplicates (yaml-cpp keeps both; one would silently win).
class Seen {
 public:
  /// False (and a problem) if `key` was already seen.
  bool fresh(const std::string& file, const YAML::Node& key_node, const std::string& context,
             Problems& problems) {
    const std::string k = key_node.Scalar();
    const auto [it, inserted] = lines_.emplace(k, line_of(key_node));
    if (!inserted) {
      problems.add(where(file, key_node) + ": " + context + k + ": duplicate key (first at line " +
                   std::to_string(it->second) + ")");
    }
    return inserted;
  }

 private:
  std::map<std::string, int> lines_;
};

void parse_axis(const std::string& file, const std::string& name, const YAML::Node& v,
                SweepSpec& spec, Problems& problems) {
  SweepAxis axis;
  axis.name = name;
  const std::string ctx = "grid." + name;
  const auto bad = [&](const YAML::Node& at, const std::string& what) {
    problems.add(where(file, at) + ": " + ctx + ": " + what);
  };
  if (v.IsSequence()) {
    if (v.size() == 0) return bad(v, "expected at least one value, got an empty list");
    const bool cases = v[0].IsMap();
    axis.is_case = cases;
    std::map<std::string, int> label_lines;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const YAML::Node item = v[i];
      if (cases != item.IsMap()) return bad(item, "mix of values and case maps");
      if (!cases) {
        if (!item.IsScalar()) {
          return bad(item, "expected a scalar value, got " +
                               std::string(item.IsSequence() ? "a list" : "nothing"));
        }
      } else {
        std::string label;
        std::vector<std::string> ov;
        Seen seen;
        for (const auto& kv : item) {
          if (!kv.first.IsScalar()) return bad(kv.first, "expected a key name");
          if (!seen.fresh(file, kv.first, ctx + "[" + std::to_string(i) + "].", problems)) continue;
          const std::string k = kv.first.Scalar();
          if (k == "label") {
            if (!kv.second.IsScalar() || kv.second.Scalar().empty()) {
              bad(kv.second, "label: expected a non-empty text");
            }
            label = flow_text(kv.second);
          } else {
            ov.push_back(k + "=" + flow_text(kv.second));
          }
        }
        if (ov.empty()) return bad(item, "a case needs at least one scenario key besides label");
        if (label.empty()) label = join(ov, ",");
        axis.labels.push_back(label);
        axis.overrides.push_back(std::move(ov));
        axis.lines.push_back(line_of(item));
      }
      if (!cases) {
        axis.labels.push_back(item.Scalar());
        axis.overrides.push_back({name + "=" + item.Scalar()});
        axis.lines.push_back(line_of(item));
      }
      const auto [it, fresh] = label_lines.emplace(axis.labels.back(), line_of(item));
      if (!fresh) {
        bad(item, std::string(cases ? "duplicate label '" : "duplicate value '") +
                      axis.labels.back() + "' (first at line " + std::to_string(it->second) + ")");
      }
    }
  } else if (v.IsMap()) {
    Seen seen;
    bool ok = true;
    for (const auto& kv : v) {
      const std::string k = kv.first.Scalar();
      if (!seen.fresh(file, kv.first, ctx + ".", problems)) ok = false;
      if (k != "start" && k != "stop" && k != "step") {
        bad(kv.first, "unknown range key '" + k + "' (expected start, stop, step)");
        ok = false;
      }
    }
    const auto get = [&](const char* k) -> std::optional<double> {
      const YAML::Node n = v[k];
      if (!n.IsDefined()) {
        bad(v, std::string("a range needs start, stop and step; ") + k + " is missing");
        return std::nullopt;
      }
      const auto d = n.IsScalar() ? as_number(n.Scalar()) : std::nullopt;
      if (!d || !std::isfinite(*d)) {
        bad(n, std::string(k) + ": expected a finite number, got " +
                   (n.IsScalar() ? n.Scalar() : std::string("a list or map")));
        return std::nullopt;
      }
      return d;
    };
    const auto start = get("start"), stop = get("stop"), step = get("step");
    if (!ok || !start || !stop || !step) return;
    if (*step == 0.0) return bad(v, "step: expected a non-zero number, got 0");
    const double span = (*stop - *start) / *step;
    if (span < 0.0) {
      return bad(v, "step " + number_text(*step) + " leads away from stop (start " +
                        number_text(*start) + ", stop " + number_text(*stop) + ")");
    }
    const double count = std::floor(span + 1e-9) + 1.0;
    if (!std::isfinite(count) || count > static_cast<double>(kMaxAxisPoints)) {
      char n_text[32];
      std::snprintf(n_text, sizeof n_text, "%.3g", count);
      return bad(v, "the range " + number_text(*start) + " .. " + number_text(*stop) + " step " +
                        flow_text(v["step"]) + " has " + n_text + " values (at most " +
                        std::to_string(kMaxAxisPoints) + ")");
    }
    std::map<std::string, long> seen_text;
    for (long i = 0; i < static_cast<long>(count); ++i) {
      const std::string t = number_text(*start + static_cast<double>(i) * *step);
      if (!seen_text.emplace(t, i).second) {
        return bad(v, "step " + flow_text(v["step"]) +
                          " is below the 12 significant digits values are written with: "
                          "values " +
                          std::to_string(seen_text[t]) + " and " + std::to_string(i) +
                          " are both " + t);
      }
      axis.labels.push_back(t);
      axis.overrides.push_back({name + "=" + t});
      axis.lines.push_back(line_of(v));
    }
  } else {
    return bad(v, "expected a list of values or {start, stop, step}");
  }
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
  spec.axes.push_back(std::move(axis));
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

namespace {

/// A scenario loader message with the overrides' "--set" replaced by where they are in
/// the sweep file: "--set: payload.antenas: unknown key ..." becomes
/// "fig3.yaml:20: grid: payload.antenas: unknown key ...". `origins` holds (key, where) of
/// every override that may be at fault, most specific first.
std::string relocate(const std::string& message,
                     const std::vector<std::pair<std::string, std::string>>& origins,
                     const std::string& fallback) {
  std::string out;
  std::istringstream in(message);
  for (std::string line; std::getline(in, line);) {
    static const std::string kSet = "--set: ";
    std::string located = fallback + ": " + line;
    if (line.rfind(kSet, 0) == 0) {
      const std::string rest = line.substr(kSet.size());
      const std::string key = rest.substr(0, rest.find(": "));
      for (const auto& [k, w] : origins) {
        if (key == k || key.rfind(k + ".", 0) == 0 || key.rfind(k + "[", 0) == 0) {
          located = w + ": " + rest;
          break;
        }
      }
    }
    out += (out.empty() ? "" : "\n") + located;
  }
  return out;
}

std::string key_of(const std::string& override_text) {
  return override_text.substr(0, override_text.find('='));
}

/// Validates a parsed sweep through the scenario schema (see parse_sweep).
void validate_sweep(SweepSpec& s, Problems& problems) {
  const std::string& file = s.source;
  std::vector<std::pair<std::string, std::string>> base_origins;
  for (std::size_t i = s.overrides.size(); i-- > 0;) {  // a later override wins: look there first
    const int line = i < s.override_lines.size() ? s.override_lines[i] : 0;
    base_origins.emplace_back(key_of(s.overrides[i]),
                              line > 0 ? where(file, line) + ": scenario" : std::string("--set"));
  }
  const auto load = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> ov = s.overrides;
    ov.insert(ov.end(), extra.begin(), extra.end());
    return scenarios::load_scenario(s.base_yaml, s.base, ov);
  };
  try {
    const scenarios::Scenario base = load({});
    s.layouts_pinned = base.ground_nodes.positions_explicit;
  } catch (const scenarios::ScenarioError& e) {
    problems.add(relocate(e.what(), base_origins, where(file, 0) + ": base " + s.base));
    return;  // every grid point would repeat it
  }

  // Two axes setting one key: the later would silently win over the earlier.
  std::map<std::string, std::size_t> key_axis;
  for (std::size_t d = 0; d < s.axes.size(); ++d) {
    std::set<std::string> keys;
    for (const auto& ov : s.axes[d].overrides)
      for (const auto& o : ov) keys.insert(key_of(o));
    for (const auto& k : keys) {
      const auto [it, fresh] = key_axis.emplace(k, d);
      if (!fresh) {
        problems.add(where(file, s.axes[d].lines.front()) + ": grid." + s.axes[d].name + ": sets " +
                     k + ", which grid." + s.axes[it->second].name + " (line " +
                     std::to_string(s.axes[it->second].lines.front()) + ") sets too");
      }
    }
  }

  // Each axis value on its own, at its line.
  constexpr std::size_t kReportPerAxis = 3;
  constexpr std::size_t kAllValuesUpTo = 20'000;
  for (const SweepAxis& a : s.axes) {
    const std::size_t n = a.labels.size();
    const std::size_t stride = n <= kAllValuesUpTo ? 1 : n / 1000;
    std::size_t failed = 0;
    for (std::size_t p = 0; p < n; p += (p + stride < n || p == n - 1) ? stride : n - 1 - p) {
      try {
        (void)load(a.overrides[p]);
      } catch (const scenarios::ScenarioError& e) {
        if (++failed > kReportPerAxis) continue;
        auto origins = base_origins;
        const std::string at =
            where(file, a.lines[p]) + ": grid" +
            (a.is_case ? "." + a.name + "[" + std::to_string(p) + "] (" + a.labels[p] + ")"
                       : std::string());
        for (const auto& o : a.overrides[p]) origins.insert(origins.begin(), {key_of(o), at});
        const std::string msg = relocate(e.what(), origins, at);
        problems.add(msg);
        // An unknown key fails every value alike: once is enough.
        if (!a.is_case && msg.find("unknown key") != std::string::npos) break;
      }
      if (p == n - 1) break;
    }
    if (failed > kReportPerAxis) {
      problems.add(where(file, a.lines.front()) + ": grid." + a.name + ": " +
                   std::to_string(failed - kReportPerAxis) + " more values fail");
    }
  }
  if (!problems.empty()) return;

  // Every grid point as a whole: relations between keys of different axes.
  const std::size_t G = s.grid_points();
  if (s.axes.empty() || G > kMaxJointlyValidatedPoints) return;
  // In parallel (a scenario load with its vehicle checks takes milliseconds); reported in
  // grid order, so the message does not depend on the thread count.
  std::vector<std::string> errors(G);
  std::vector<char> point_pinned(G, 0);
  std::atomic<std::size_t> next{0};
  const auto check = [&] {
    for (std::size_t g = next.fetch_add(1); g < G; g = next.fetch_add(1)) {
      const auto ov = s.grid_overrides(g);
      try {
        point_pinned[g] = load(ov).ground_nodes.positions_explicit ? 1 : 0;
      } catch (const scenarios::ScenarioError& e) {
        const std::string at =
            where(file, 0) + ": grid point " + std::to_string(g) + " (" + join(ov, "; ") + ")";
        auto origins = base_origins;
        for (const auto& o : ov) origins.insert(origins.begin(), {key_of(o), at});
        errors[g] = relocate(e.what(), origins, at);
      } catch (const std::exception& e) {  // no exception may leave a worker thread
        errors[g] = where(file, 0) + ": grid point " + std::to_string(g) + ": " + e.what();
      }
    }
  };
  const std::size_t n_threads =
      std::min<std::size_t>({G, 8, std::max(1u, std::thread::hardware_concurrency())});
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < n_threads; ++t) pool.emplace_back(check);
  check();
  for (auto& t : pool) t.join();
  std::size_t failed = 0;
  bool pinned = true;
  for (std::size_t g = 0; g < G; ++g) {
    pinned = pinned && point_pinned[g] != 0;
    if (errors[g].empty()) continue;
    if (++failed <= kReportPerAxis) problems.add(errors[g]);
  }
  if (failed > kReportPerAxis) {
    problems.add(where(file, 0) + ": " + std::to_string(failed - kReportPerAxis) +
                 " more grid points fail");
  }
  s.layouts_pinned = pinned;
}

std::optional<std::uint64_t> as_uint64(const std::string& text) {
  std::uint64_t v = 0;
  const char* first = text.data();
  const char* last = first + text.size();
  const auto res = std::from_chars(first, last, v);
  if (res.ec != std::errc() || res.ptr != last || first == last) return std::nullopt;
  return v;
}

void check_instance_count(const SweepSpec& s, Problems& problems) {
  std::size_t n = static_cast<std::size_t>(s.monte_carlo);
  for (const auto& a : s.axes) {
    if (a.labels.empty()) continue;
    if (n > kMaxInstances / a.labels.size()) {
      n = kMaxInstances + 1;
      break;
    }
    n *= a.labels.size();
  }
  if (n > kMaxInstances) {
    std::string shape;
    for (const auto& a : s.axes) shape += std::to_string(a.labels.size()) + " x ";
    problems.add(s.source + ": " + shape + std::to_string(s.monte_carlo) +
                 " Monte Carlo is more than the " + std::to_string(kMaxInstances) +
                 " instances a sweep may have; split it into several sweeps");
  }
}

/// Parses and validates; `base_yaml` given: the base scenario's text as frozen in a sweep
/// folder (the base file is not read again).
SweepSpec parse_sweep_impl(const std::string& text, const std::string& file,
                           const std::vector<std::string>& sets, const std::string* base_yaml) {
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
  Problems problems;

  static const char* const kKnown[] = {"name", "description", "base", "scenario", "monte_carlo",
                                       "seed", "fly",         "grid", "record",   "plot"};
  Seen top;
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) {
      problems.add(where(file, kv.first) + ": expected a key name");
      continue;
    }
    const std::string k = kv.first.Scalar();
    (void)top.fresh(file, kv.first, "", problems);
    if (std::find(std::begin(kKnown), std::end(kKnown), k) == std::end(kKnown)) {
      problems.add(where(file, kv.first) + ": unknown sweep key '" + k +
                   "' (known: name, description, base, scenario, monte_carlo, seed, fly, grid, "
                   "record, plot)");
    }
  }
  const auto scalar = [&](const char* key) -> std::optional<std::string> {
    const YAML::Node n = root[key];
    if (!n.IsDefined() || n.IsNull()) return std::nullopt;
    if (!n.IsScalar()) {
      problems.add(where(file, n) + ": " + key + ": expected a single value, got a " +
                   (n.IsSequence() ? "list" : "map"));
      return std::nullopt;
    }
    return n.Scalar();
  };
  if (const auto v = scalar("name")) {
    if (v->empty() || v->find_first_of("\n\r\t") != std::string::npos) {
      problems.add(where(file, root["name"]) + ": name: expected one line of text");
    } else {
      s.name = *v;
    }
  }
  if (const auto v = scalar("monte_carlo")) {
    const auto n = as_uint64(*v);
    if (!n || *n < 1 || *n > static_cast<std::uint64_t>(kMaxMonteCarlo)) {
      problems.add(where(file, root["monte_carlo"]) + ": monte_carlo: expected an integer in [1, " +
                   std::to_string(kMaxMonteCarlo) + "], got " + *v);
    } else {
      s.monte_carlo = static_cast<int>(*n);
    }
  }
  if (const auto v = scalar("seed")) {
    const auto n = as_uint64(*v);
    if (!n) {
      problems.add(where(file, root["seed"]) +
                   ": seed: expected an integer in [0, 18446744073709551615], got " + *v);
    } else {
      s.seed = *n;
    }
  }
  if (const auto v = scalar("fly")) {
    bool b = false;
    if (!YAML::convert<bool>::decode(root["fly"], b)) {
      problems.add(where(file, root["fly"]) + ": fly: expected true or false, got " + *v);
    }
    s.fly = b;
  }
  if (const YAML::Node d = root["description"]; d && !d.IsNull() && !d.IsScalar()) {
    problems.add(where(file, d) + ": description: expected text");
  }
  if (const YAML::Node pl = root["plot"]; pl && !pl.IsNull() && !pl.IsMap()) {
    problems.add(where(file, pl) + ": plot: expected a map of plot settings");
  }

  if (const YAML::Node b = root["base"]; b) {
    if (!b.IsScalar() || b.Scalar().empty()) {
      problems.add(where(file, b) + ": base: expected `default` or a scenario path");
    } else if (b.Scalar() != "default") {
      const fs::path p = fs::path(file).parent_path() / b.Scalar();
      s.base = p.lexically_normal().string();
      if (base_yaml != nullptr) {
        s.base_yaml = *base_yaml;
      } else {
        try {
          s.base_yaml = read_text(p, "base scenario");
        } catch (const SweepError& e) {
          problems.add(where(file, b) + ": base: " + e.what());
        }
      }
    }
  }
  if (s.base == "default")
    s.base_yaml = base_yaml ? *base_yaml : scenarios::default_scenario_yaml();

  if (const YAML::Node sc = root["scenario"]; sc && !sc.IsNull()) {
    if (!sc.IsMap()) {
      problems.add(where(file, sc) + ": scenario: expected a map of scenario keys");
    } else {
      Seen seen;
      for (const auto& kv : sc) {
        if (!kv.first.IsScalar() || !seen.fresh(file, kv.first, "scenario.", problems)) continue;
        s.overrides.push_back(kv.first.Scalar() + "=" + flow_text(kv.second));
        s.override_lines.push_back(line_of(kv.first));
      }
    }
  }
  for (const auto& o : sets) {
    s.overrides.push_back(o);
    s.override_lines.push_back(0);
    s.sets.push_back(o);
  }
  if (const YAML::Node g = root["grid"]; g && !g.IsNull()) {
    if (!g.IsMap()) {
      problems.add(where(file, g) + ": grid: expected a map of key: values");
    } else {
      Seen seen;
      for (const auto& kv : g) {
        if (!kv.first.IsScalar()) {
          problems.add(where(file, kv.first) + ": grid: expected a key name");
          continue;
        }
        if (!seen.fresh(file, kv.first, "grid.", problems)) continue;
        parse_axis(file, kv.first.Scalar(), kv.second, s, problems);
      }
    }
  }
  if (const YAML::Node r = root["record"]; r && !r.IsNull()) {
    if (!r.IsSequence()) {
      problems.add(where(file, r) + ": record: expected a list (gn_bits, layout, trajectory)");
    } else {
      for (const auto& item : r) {
        const std::string v = item.IsScalar() ? item.Scalar() : std::string("(a list or map)");
        if (v == "gn_bits") {
          s.record_gn_bits = true;
        } else if (v == "layout") {
          s.record_layout = true;
        } else if (v == "trajectory") {
          s.record_trajectory = true;
        } else {
          problems.add(where(file, item) + ": record: unknown item '" + v +
                       "' (expected gn_bits, layout, trajectory)");
        }
      }
    }
  }
  check_instance_count(s, problems);
  problems.throw_if_any();
  validate_sweep(s, problems);
  problems.throw_if_any();
  return s;
}

}  // namespace

SweepSpec parse_sweep(const std::string& text, const std::string& file,
                      const std::vector<std::string>& sets) {
  return parse_sweep_impl(text, file, sets, nullptr);
}

SweepSpec detail::parse_sweep_with_base(const std::string& text, const std::string& file,
                                        const std::vector<std::string>& sets,
                                        const std::string& base_yaml) {
  return parse_sweep_impl(text, file, sets, &base_yaml);
}

SweepSpec load_sweep_file(const fs::path& file, const std::vector<std::string>& sets) {
  return parse_sweep(read_text(file, "sweep file"), file.string(), sets);
}

void add_overrides(SweepSpec& spec, const std::vector<std::string>& sets) {
  for (const auto& o : sets) {
    spec.overrides.push_back(o);
    spec.override_lines.push_back(0);
    spec.sets.push_back(o);
  }
  Problems problems;
  validate_sweep(spec, problems);
  problems.throw_if_any();
}

void set_monte_carlo(SweepSpec& spec, long monte_carlo) {
  if (monte_carlo < 1 || monte_carlo > kMaxMonteCarlo) {
    throw SweepError("--mc: expected an integer in [1, " + std::to_string(kMaxMonteCarlo) +
                     "], got " + std::to_string(monte_carlo));
  }
  SweepSpec probe = spec;
  probe.monte_carlo = static_cast<int>(monte_carlo);
  Problems problems;
  check_instance_count(probe, problems);
  problems.throw_if_any();
  spec.monte_carlo = probe.monte_carlo;
}

std::vector<std::string> sweep_warnings(const SweepSpec& spec) {
  std::vector<std::string> out;
  if (spec.layouts_pinned && spec.monte_carlo > 1) {
    out.push_back(spec.source + ": monte_carlo: " + std::to_string(spec.monte_carlo) +
                  " layouts over pinned GN positions (ground_nodes.positions_m): every Monte "
                  "Carlo layout is the same; only the seeded wind turbulence of a flight differs");
  }
  return out;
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
  const double started_unix = detail::unix_now_s();
  const SweepDir dir{out_dir};
  const Shard shard = options.shard;
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw SweepError("--shard: index " + std::to_string(shard.index) + " outside 0.." +
                     std::to_string(shard.count - 1));
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!ec && !shard.whole()) fs::create_directories(out_dir / "shards", ec);
  if (ec) throw SweepError(out_dir.string() + ": cannot create output folder: " + ec.message());
  write_sweep_dir_spec(spec, out_dir);

  SweepOutcome out;
  out.h5_path = shard.whole() ? dir.h5() : fs::path();
  out.journal_path = dir.journal(shard);
  const auto M = static_cast<std::size_t>(spec.monte_carlo);

  // Own journal (locked, appended), then every other journal of the folder, read only:
  // an instance another shard or an earlier layout of shards finished is not run again.
  std::vector<InstanceResult> own;
  detail::Journal journal(out.journal_path, spec.hash(), spec.name, own);
  Collected c;
  detail::collect_other_journals(spec, out_dir, out.journal_path, own, c);
  std::vector<InstanceResult>& results = c.results;
  std::vector<char>& done = c.done;

  const std::vector<std::size_t> share = shard_instances(spec, shard);
  out.total = share.size();
  std::vector<std::size_t> pending;
  std::size_t failed = 0;
  for (const std::size_t i : share) {
    if (!done[i]) {
      pending.push_back(i);
    } else {
      ++out.resumed;
      failed += results[i].status != InstanceStatus::ok;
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

  char host[256] = "?";
  (void)::gethostname(host, sizeof host - 1);
  const auto write_progress = [&](bool finished) {
    detail::ProgressRecord p;
    p.shard = shard;
    p.started_unix_s = started_unix;
    p.updated_unix_s = detail::unix_now_s();
    p.done = out.resumed + run_count;
    p.total = out.total;
    p.resumed = out.resumed;
    p.run = run_count;
    p.jobs = static_cast<int>(jobs);
    p.finished = finished;
    p.host = host;
    p.pid = static_cast<long>(::getpid());
    detail::write_text_atomic(dir.progress(shard), detail::encode_progress(p));
  };
  write_progress(pending.empty());

  std::vector<std::thread> threads;
  if (!pending.empty()) {
    for (std::size_t t = 0; t < jobs; ++t) threads.emplace_back(worker);
  }
  const auto report = [&](bool final_call) {
    if (!options.progress) return;
    SweepProgress p;
    p.total = out.total;
    p.resumed = out.resumed;
    p.done = out.resumed + run_count;
    p.failed = failed;
    p.elapsed_s = seconds_since(t0);
    p.rate_per_s = p.elapsed_s > 0.0 ? static_cast<double>(run_count) / p.elapsed_s : 0.0;
    p.eta_s = p.rate_per_s > 0.0 ? static_cast<double>(out.total - p.done) / p.rate_per_s : kNaN;
    p.final = final_call;
    options.progress(p);
  };
  auto last_checkpoint = Clock::now();
  auto last_progress_file = Clock::now();
  {
    std::unique_lock lock(mu);
    while (finished_workers < threads.size()) {
      cv.wait_for(lock, std::chrono::duration<double>(options.progress_interval_s));
      report(false);
      if (seconds_since(last_progress_file) >= options.progress_file_interval_s) {
        try {
          write_progress(false);
        } catch (...) {
          if (!error) error = std::current_exception();
          stop = true;
        }
        last_progress_file = Clock::now();
      }
      if (shard.whole() && seconds_since(last_checkpoint) >= options.checkpoint_interval_s &&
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

  if (shard.whole()) write_sweep_h5(out.h5_path, spec, results, done);
  out.run = run_count;
  out.failed = failed;
  out.complete = out.resumed + run_count == out.total;
  out.wall_time_s = seconds_since(t0);
  write_progress(out.complete);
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
