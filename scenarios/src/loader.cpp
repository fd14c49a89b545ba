// Scenario loading: YAML text -> rows of the schema -> resolved, validated Scenario.
// Errors are collected per phase (reading, each key's check, relations between keys)
// and thrown together, one line each, so a user fixes a file in one pass.

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "schema.hpp"
#include "skyrelay/common/rng.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios {
namespace {

using detail::ItemLines;
using detail::Row;
using detail::ValueError;

constexpr const char* kSetSource = "--set";

/// Where a key got its value.
struct Origin {
  std::string source;  ///< file name or "--set"
  int line = 0;        ///< 1-based; 0 for --set
  int order = 0;       ///< position in the sequence of assignments, to find "set last"
};

std::string parent_of(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? std::string() : key.substr(0, dot);
}

std::string leaf_of(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

/// Index of the schema: rows by key, and the sections (proper dotted prefixes of keys).
struct Index {
  std::map<std::string, const Row*> rows;
  std::set<std::string> sections;
  std::vector<std::string> names;                      ///< keys and sections, in schema order
  std::vector<std::string> name_leaves, name_parents;  ///< leaf_of, parent_of of each name

  Index() {
    for (const auto& row : detail::schema()) {
      for (std::string p = parent_of(row.key); !p.empty(); p = parent_of(p)) {
        if (sections.insert(p).second) names.push_back(p);
      }
      rows[row.key] = &row;
      names.push_back(row.key);
    }
    for (const auto& n : names) {
      name_leaves.push_back(leaf_of(n));
      name_parents.push_back(parent_of(n));
    }
  }

  /// Keys and sections directly under `section` ("" = top level).
  std::vector<std::string> children(const std::string& section) const {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (name_parents[i] == section) out.push_back(name_leaves[i]);
    }
    return out;
  }

  /// The known key or section `full` most plausibly meant. A misplaced key
  /// (`mass_kg` at the top level) matches on its last component, across sections.
  std::optional<std::string> suggest(const std::string& full) const {
    const std::string leaf = leaf_of(full);
    const std::string parent = parent_of(full);
    const std::size_t limit = std::max<std::size_t>(2, leaf.size() / 3);
    std::optional<std::string> best;
    std::size_t best_score = 0;
    for (std::size_t i = 0; i < names.size(); ++i) {
      // Only a score within the limit and below the best so far matters (the first of equal
      // scores wins), so every distance is computed only up to that cap: a key of a million
      // characters, or a file of 10^5 unknown keys, would otherwise cost seconds.
      if (best && best_score == 0) break;
      const std::size_t cap = best ? std::min(limit, best_score - 1) : limit;
      // One extra for moving sections, so a same-section typo wins a tie.
      const std::size_t move_cost = name_parents[i] == parent ? 0 : 1;
      const std::size_t score =
          std::min(detail::edit_distance(full, names[i], cap),
                   detail::edit_distance(leaf, name_leaves[i], cap) + move_cost);
      if (score <= cap) {
        best = names[i];
        best_score = score;
      }
    }
    return best;
  }
};

const Index& index() {
  static const Index idx;
  return idx;
}

/// Throws YAML::ParserException where yaml-cpp's document loop would stop making progress.
/// yaml-cpp 0.7's LoadAll loops for ever, appending null documents until memory runs out, on
/// a token no document rule consumes (a file holding only ",": yaml-cpp issue 1040, fixed
/// upstream after 0.8.0). Each document is parsed here with an event handler that keeps
/// nothing; a document that starts where the previous one started means no token was
/// consumed, so LoadAll would never end.
void check_parser_progress(const std::string& yaml_text) {
  struct DocumentStarts final : YAML::EventHandler {
    std::optional<YAML::Mark> previous, current;
    void OnDocumentStart(const YAML::Mark& mark) override {
      previous = current;
      current = mark;
    }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                         YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                    YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
  };
  std::istringstream in(yaml_text);
  YAML::Parser parser(in);
  DocumentStarts starts;
  while (parser.HandleNextDocument(starts)) {
    if (starts.previous && starts.previous->pos == starts.current->pos) {
      const std::size_t at = static_cast<std::size_t>(std::max(starts.current->pos, 0));
      const std::string token = at < yaml_text.size() ? yaml_text.substr(at, 1) : "";
      throw YAML::ParserException(*starts.current, "unexpected '" + token + "'");
    }
  }
}

}  // namespace

Scenario profile_defaults(Profile profile) {
  Scenario s;
  s.profile = profile;
  if (profile == Profile::paper) {
    s.planner.power_model = planner::PowerModelKind::paper;
    s.physics.power = PowerSource::table_fit;
    s.planner.energy_reserve_fraction = 0.0;
    s.uav.max_accel_mps2 = std::numeric_limits<double>::infinity();
    s.mission.takeoff_landing = false;
  }
  return s;
}

namespace {

class Loader {
 public:
  explicit Loader(std::string source_name) : file_(std::move(source_name)) {}

  Scenario run(const std::string& yaml_text, const std::vector<std::string>& overrides,
               KeyOrigins* origins) {
    read_file(yaml_text);
    for (const auto& o : overrides) read_override(o);
    throw_if_errors();
    // A profile changes the defaults every other key starts from: read again over them, so
    // a key the file or --set gives wins over the profile wherever it stands.
    if (s_.profile != Profile::vehicle) {
      s_ = profile_defaults(s_.profile);
      origins_.clear();
      assignments_ = 0;
      read_file(yaml_text);
      for (const auto& o : overrides) read_override(o);
      throw_if_errors();
    }

    // Each key on its own first, so relations are only judged between sane values.
    resolve_count();
    for (const auto& row : detail::schema()) {
      for (const auto& f : row.check(s_)) report(row.key + f.suffix, f.message);
    }
    throw_if_errors();

    if (s_.uav.motor_auto) s_.uav.motor = detail::auto_motor(s_.payload.type);
    if (!s_.ground_nodes.positions_explicit) place_ground_nodes();
    for (const auto& c : detail::cross_checks()) {
      for (const auto& f : c.check(s_)) report_cross(f);
    }
    throw_if_errors();
    if (origins != nullptr) {
      origins->clear();
      for (const auto& [key, o] : origins_) {
        if (key.find('[') == std::string::npos) (*origins)[key] = where(o);
      }
    }
    return s_;
  }

 private:
  void read_file(const std::string& yaml_text) {
    std::vector<YAML::Node> docs;
    try {
      check_parser_progress(yaml_text);
      docs = YAML::LoadAll(yaml_text);
    } catch (const YAML::ParserException& e) {
      throw ScenarioError({{file_, e.mark.line + 1, false, "",
                            "YAML syntax error: " + e.msg + " (column " +
                                std::to_string(e.mark.column + 1) + ")"}});
    }
    if (docs.size() > 1) {
      throw ScenarioError({{file_, detail::line_of(docs[1]), false, "",
                            "expected one YAML document, got " + std::to_string(docs.size())}});
    }
    if (docs.empty() || docs[0].IsNull()) return;  // an empty file is all defaults
    std::map<std::string, int> seen;
    walk(docs[0], "", file_, seen);
  }

  void read_override(const std::string& text) {
    const auto eq = text.find('=');
    std::string key = eq == std::string::npos ? "" : text.substr(0, eq);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key.empty()) {
      errors_.push_back(
          {kSetSource, 0, false, "", "expected dotted.key=value, got '" + text + "'"});
      return;
    }
    const std::string value_text = text.substr(eq + 1);
    YAML::Node value;
    try {
      // All documents, as a file's: Load would silently keep the first of "1\n---\n2".
      check_parser_progress(value_text);
      const std::vector<YAML::Node> docs = YAML::LoadAll(value_text);
      if (docs.size() > 1) {
        errors_.push_back({kSetSource, 0, false, key,
                           "expected one YAML value, got " + std::to_string(docs.size()) +
                               " documents in '" + value_text + "'"});
        return;
      }
      if (!docs.empty()) value = docs[0];
    } catch (const YAML::ParserException& e) {
      errors_.push_back(
          {kSetSource, 0, false, key, "cannot parse '" + value_text + "' as YAML: " + e.msg});
      return;
    }
    std::map<std::string, int> seen;  // a later --set of the same key simply wins
    assign(key, value, 0, kSetSource, seen);
  }

  /// Reads the entries of a section (or the top level) node.
  void walk(const YAML::Node& node, const std::string& section, const std::string& source,
            std::map<std::string, int>& seen) {
    if (node.IsNull()) return;  // `render:` with nothing under it
    if (!node.IsMap()) {
      const auto known = index().children(section);
      report_at(source, detail::line_of(node), section.empty() ? "(top level)" : section,
                "expected a map of keys (" + detail::join(known, ", ") + "), got " +
                    detail::describe(node));
      return;
    }
    for (const auto& kv : node) {
      const int line = kv.first.Mark().line + 1;
      if (!kv.first.IsScalar()) {
        report_at(source, line, section.empty() ? "(top level)" : section,
                  "expected a key name, got " + detail::describe(kv.first));
        continue;
      }
      const std::string full =
          section.empty() ? kv.first.Scalar() : section + "." + kv.first.Scalar();
      // yaml-cpp keeps duplicate keys (and `uav.mass_kg:` may repeat `uav: {mass_kg:}`);
      // one would silently override the other, so a duplicate is an error.
      if (const auto [it, fresh] = seen.emplace(full, line); !fresh) {
        report_at(source, line, full,
                  source == kSetSource
                      ? "duplicate key"
                      : "duplicate key (first at line " + std::to_string(it->second) + ")");
        continue;
      }
      assign(full, kv.second, line, source, seen);
    }
  }

  /// Gives `value` to the key or section `full`.
  /// `seen`: keys already given by this source, for duplicates.
  void assign(const std::string& full, const YAML::Node& value, int line, const std::string& source,
              std::map<std::string, int>& seen) {
    const Index& idx = index();
    if (const auto it = idx.rows.find(full); it != idx.rows.end()) {
      ItemLines item_lines;
      try {
        it->second->read(value, s_, item_lines);
      } catch (const ValueError& e) {
        report_at(source, e.line > 0 ? e.line : line, full + e.suffix, e.message);
        return;
      }
      const int order = ++assignments_;
      origins_[full] = {source, line, order};
      for (const auto& [suffix, item_line] : item_lines) {
        origins_[full + suffix] = {source, source == kSetSource ? 0 : item_line, order};
      }
      return;
    }
    if (idx.sections.count(full) != 0) {
      walk(value, full, source, seen);
      return;
    }
    std::string message = "unknown key";
    if (const auto near = idx.suggest(full)) {
      message += "; did you mean `" + *near + "`?";
    } else {
      const std::string section = parent_of(full);
      message += "; known " +
                 (section.empty() ? std::string("at the top level") : "in " + section) + ": " +
                 detail::join(idx.children(section), ", ");
    }
    report_at(source, line, full, message);
  }

  /// `ground_nodes.count` follows a listed `positions_m` unless it was given too.
  void resolve_count() {
    auto& gn = s_.ground_nodes;
    if (!gn.positions_explicit) return;
    const int listed = static_cast<int>(gn.positions_m.size());
    const auto count_origin = origins_.find("ground_nodes.count");
    if (count_origin != origins_.end() && gn.count != listed) {
      report("ground_nodes.positions_m",
             "expected " + std::to_string(gn.count) + " positions to match ground_nodes.count (" +
                 where(count_origin->second) + "), got " + std::to_string(listed) +
                 "; leave out ground_nodes.count to let it follow the list");
      return;
    }
    gn.count = listed;
  }

  /// Uniform in [-L/2, L/2)^2, x then y per GN, from a stream of its own.
  void place_ground_nodes() {
    Rng rng(derive_seed(s_.seed, 0));
    const double half = s_.area.side_m / 2.0;
    auto& positions = s_.ground_nodes.positions_m;
    positions.clear();
    positions.reserve(static_cast<std::size_t>(s_.ground_nodes.count));
    for (int i = 0; i < s_.ground_nodes.count; ++i) {
      const double x = rng.uniform(-half, half);
      const double y = rng.uniform(-half, half);
      positions.emplace_back(x, y);
    }
  }

  static std::string where(const Origin& o) {
    return o.line > 0 ? o.source + ":" + std::to_string(o.line) : o.source;
  }

  void report_at(const std::string& source, int line, const std::string& key,
                 const std::string& message) {
    // An override has no lines: its YAML value is parsed on its own.
    errors_.push_back({source, source == kSetSource ? 0 : line, false, key, message});
  }

  /// A key's own check failed: point at where it was set ("[3]" items at their line).
  void report(const std::string& key, const std::string& message) {
    auto it = origins_.find(key);
    if (it == origins_.end()) it = origins_.find(key.substr(0, key.find('[')));
    errors_.push_back(issue_at(it != origins_.end() ? &it->second : nullptr, key, message));
  }

  /// A relation failed: name its first key, at the line that set it, or else at the
  /// line of whichever other involved key was set last (the likely culprit).
  void report_cross(const detail::CrossFinding& f) {
    const auto origin_of = [this](const std::string& k) {
      auto it = origins_.find(k);
      if (it == origins_.end()) it = origins_.find(k.substr(0, k.find('[')));
      return it;
    };
    std::string key = f.keys.front();
    auto chosen = origin_of(key);
    if (chosen == origins_.end()) {
      for (const auto& k : f.keys) {
        const auto it = origin_of(k);
        if (it != origins_.end() &&
            (chosen == origins_.end() || it->second.order > chosen->second.order)) {
          chosen = it;
          key = k;
        }
      }
    }
    errors_.push_back(
        issue_at(chosen != origins_.end() ? &chosen->second : nullptr, key, f.message));
  }

  /// Where a key was set, or its built-in default when `origin` is null.
  ScenarioIssue issue_at(const Origin* origin, const std::string& key,
                         const std::string& message) const {
    if (origin == nullptr) return {file_, 0, true, key, message};
    return {origin->source, origin->line, false, key, message};
  }

  void throw_if_errors() const {
    if (!errors_.empty()) throw ScenarioError(errors_);
  }

  std::string file_;
  Scenario s_;
  std::map<std::string, Origin> origins_;
  std::vector<ScenarioIssue> errors_;
  int assignments_ = 0;
};

}  // namespace

std::string format_issue(const ScenarioIssue& issue) {
  std::string out = issue.source;
  if (issue.builtin_default) {
    out += " (built-in default)";
  } else if (issue.line > 0) {
    out += ":";
    out += std::to_string(issue.line);
  }
  if (!issue.key.empty()) {
    out += ": ";
    out += issue.key;
  }
  out += ": ";
  out += issue.message;
  return out;
}

namespace {
std::string join_issues(const std::vector<ScenarioIssue>& issues) {
  std::string text;
  for (const auto& i : issues) {
    if (!text.empty()) text += "\n";
    text += format_issue(i);
  }
  return text;
}
}  // namespace

ScenarioError::ScenarioError(std::vector<ScenarioIssue> issues)
    : std::runtime_error(join_issues(issues)),
      issues_(std::make_shared<const std::vector<ScenarioIssue>>(std::move(issues))) {}

const std::vector<ScenarioIssue>& ScenarioError::issues() const {
  static const std::vector<ScenarioIssue> none;
  return issues_ ? *issues_ : none;
}

Scenario load_scenario(const std::string& yaml_text, const std::string& source_name,
                       const std::vector<std::string>& overrides, KeyOrigins* origins) {
  return Loader(source_name).run(yaml_text, overrides, origins);
}

std::string read_input_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // A structured issue (file, no line or key), so Python sees `file` like for any other.
  const auto unreadable = [&path](const std::string& why) {
    return ScenarioError({{path, 0, false, "", "cannot read: " + why}});
  };
  const fs::file_status st = fs::status(path, ec);
  if (ec) throw unreadable(ec.message());
  if (fs::is_directory(st)) throw unreadable("is a directory");
  if (!fs::is_regular_file(st)) {
    throw unreadable("not a regular file (a device or pipe?)");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw unreadable(ec.message());
  if (size > kMaxInputFileBytes) {
    throw ScenarioError({{path, 0, false, "",
                          "expected a file of at most " + std::to_string(kMaxInputFileBytes >> 20) +
                              " MiB, got " + std::to_string(size) + " bytes"}});
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw unreadable(std::strerror(errno));
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.bad() || static_cast<std::uintmax_t>(in.gcount()) != size) {
    throw unreadable("read error");
  }
  return text;
}

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides,
                            KeyOrigins* origins) {
  return load_scenario(read_input_file(path), path, overrides, origins);
}

Scenario load_default_scenario(const std::vector<std::string>& overrides) {
  return load_scenario(default_scenario_yaml(), "default.yaml (embedded)", overrides);
}

}  // namespace skyrelay::scenarios
