// Sweep files: parsing, validation of the whole file before anything runs, instances.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "skyrelay/common/rng.hpp"
#include "skyrelay/cosim/sweep.hpp"
#include "skyrelay/scenarios/model.hpp"
#include "sweep_files.hpp"
#include "sweep_journal.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;
using detail::join;

// ---------------------------------------------------------------------------------------
// Sweep file parsing.

int line_of(const YAML::Node& n) {
  return n.Mark().line + 1;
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
  try {
    return scenarios::read_input_file(p.string());
  } catch (const scenarios::ScenarioError& e) {
    throw SweepError(std::string(e.what()) + " (" + what + ")");
  }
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

std::vector<std::string> SweepSpec::set_overrides() const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    if (i >= override_lines.size() || override_lines[i] == 0) out.push_back(overrides[i]);
  }
  return out;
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

/// --set overrides go after the file's `scenario:` map, without a sweep-file line.
void append_sets(SweepSpec& s, const std::vector<std::string>& sets) {
  for (const auto& o : sets) {
    s.overrides.push_back(o);
    s.override_lines.push_back(0);
  }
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
    // Strictly true or false, as the scenario's booleans: yaml-cpp would also read yes, on,
    // y and their capitals (YAML 1.1), so `fly: no` could not be told from a typo.
    if (*v != "true" && *v != "false") {
      problems.add(where(file, root["fly"]) + ": fly: expected true or false, got " + *v);
    }
    s.fly = *v == "true";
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
  append_sets(s, sets);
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
  append_sets(spec, sets);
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

}  // namespace skyrelay::cosim
