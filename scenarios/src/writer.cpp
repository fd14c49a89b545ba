// to_yaml: a scenario back to a file, every key of the schema, sections nested, each
// key with its doc as a comment. Numbers are written in the shortest form that parses
// back to the same double, so load_scenario(to_yaml(s)) == s exactly.

#include <string>
#include <vector>

#include "schema.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios {
namespace {

constexpr std::size_t kLineWidth = 100;

/// Keys grouped into nested sections, in the order they first appear in the schema.
struct Section {
  std::string name;
  std::vector<const detail::Row*> rows;  ///< keys directly in this section
  std::vector<Section> children;
  std::vector<bool> order;  ///< true = next child section, false = next row

  Section& child(const std::string& child_name) {
    for (auto& c : children) {
      if (c.name == child_name) return c;
    }
    children.push_back({child_name, {}, {}, {}});
    order.push_back(true);
    return children.back();
  }
};

Section build_tree() {
  Section root;
  for (const auto& row : detail::schema()) {
    Section* s = &root;
    std::string rest = row.key;
    for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
      s = &s->child(rest.substr(0, dot));
      rest = rest.substr(dot + 1);
    }
    s->rows.push_back(&row);
    s->order.push_back(false);
  }
  return root;
}

std::string section_doc(const std::string& path) {
  for (const auto& [name, doc] : detail::section_docs()) {
    if (name == path) return doc;
  }
  return {};
}

/// `text` as comment lines at `indent`, wrapped at spaces to kLineWidth.
std::string comment(const std::string& indent, const std::string& text) {
  std::string out;
  std::string line = indent + "#";
  std::size_t at = 0;
  while (at < text.size()) {
    auto end = text.find(' ', at);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(at, end - at);
    if (line.size() + 1 + word.size() > kLineWidth && line.size() > indent.size() + 1) {
      out += line + "\n";
      line = indent + "#";
    }
    line += " " + word;
    at = end + 1;
  }
  return out + line + "\n";
}

/// What to write: every key, or only those given (with where they came from).
struct Marks {
  const KeyOrigins* origins = nullptr;
  bool only_given = false;

  const std::string* origin(const std::string& key) const {
    if (origins == nullptr) return nullptr;
    const auto it = origins->find(key);
    return it == origins->end() ? nullptr : &it->second;
  }
};

void write_row(const detail::Row& row, const Scenario& s, const std::string& indent,
               const Marks& marks, std::string& out) {
  const std::string* origin = marks.origin(row.key);
  if (marks.only_given && origin == nullptr) return;
  const detail::Written w = row.write(s);
  const std::string leaf = row.key.substr(row.key.rfind('.') + 1);
  // A given key is written as a key even when its resolved form is a comment (positions).
  const std::string lead = indent + (w.commented && origin == nullptr ? "# " : "");
  std::string doc = row.doc;
  if (!w.note.empty()) doc += "; " + w.note;
  if (origin != nullptr) {
    std::string mark = "<- ";
    mark += *origin;
    doc = mark + "; " + doc;
  }

  if (!w.items.empty()) {
    out += comment(indent, doc);
    out += lead + leaf + ":\n";
    for (const auto& item : w.items) out += lead + "  - " + item + "\n";
    return;
  }
  const std::string line = lead + leaf + ": " + w.value;
  if (line.size() + 4 + doc.size() <= kLineWidth) {
    out += line + "  # " + doc + "\n";
  } else {
    out += comment(indent, doc) + line + "\n";
  }
}

/// True if the section holds a given key, at any depth.
bool holds_given(const Section& section, const Marks& marks) {
  for (const detail::Row* row : section.rows) {
    if (marks.origin(row->key) != nullptr) return true;
  }
  for (const Section& c : section.children) {
    if (holds_given(c, marks)) return true;
  }
  return false;
}

void write_section(const Section& section, const std::string& path, const Scenario& s,
                   const std::string& indent, const Marks& marks, std::string& out) {
  std::size_t next_row = 0;
  std::size_t next_child = 0;
  for (const bool is_child : section.order) {
    if (!is_child) {
      write_row(*section.rows[next_row++], s, indent, marks, out);
      continue;
    }
    const Section& c = section.children[next_child++];
    if (marks.only_given && !holds_given(c, marks)) continue;
    const std::string child_path = path.empty() ? c.name : path + "." + c.name;
    out += "\n";
    if (const std::string doc = section_doc(child_path); !doc.empty()) {
      out += comment(indent, doc);
    }
    out += indent + c.name + ":\n";
    write_section(c, child_path, s, indent + "  ", marks, out);
  }
}

const Section& tree() {
  static const Section t = build_tree();
  return t;
}

}  // namespace

std::string to_yaml(const Scenario& s) {
  std::string out =
      "# skyrelay scenario, fully resolved: every key, after the defaults (the embedded\n"
      "# default scenario), the scenario file and --set overrides. Loading this file\n"
      "# reproduces the scenario exactly; values derived on load (GN positions placed from\n"
      "# the seed, the motor picked by `auto`) are shown in comments.\n";
  write_section(tree(), "", s, "", {}, out);
  return out;
}

std::string to_yaml(const Scenario& s, const KeyOrigins& origins, bool only_given) {
  if (origins.empty() && !only_given) return to_yaml(s);  // nothing given: the plain listing
  std::string out =
      only_given
          ? "# skyrelay scenario: only the keys the scenario file and --set gave (\"<-\" says\n"
            "# where); every other key has its default (`skyrelay scenario show`).\n"
          : "# skyrelay scenario, fully resolved: every key, after the defaults (the embedded\n"
            "# default scenario), the scenario file and --set overrides; \"<-\" marks the keys\n"
            "# the file or --set gave. Loading this file reproduces the scenario exactly.\n";
  write_section(tree(), "", s, "", {&origins, only_given}, out);
  return out;
}

}  // namespace skyrelay::scenarios
