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

void write_row(const detail::Row& row, const Scenario& s, const std::string& indent,
               std::string& out) {
  const detail::Written w = row.write(s);
  const std::string leaf = row.key.substr(row.key.rfind('.') + 1);
  const std::string lead = indent + (w.commented ? "# " : "");
  std::string doc = row.doc;
  if (!w.note.empty()) doc += "; " + w.note;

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

void write_section(const Section& section, const std::string& path, const Scenario& s,
                   const std::string& indent, std::string& out) {
  std::size_t next_row = 0;
  std::size_t next_child = 0;
  for (const bool is_child : section.order) {
    if (!is_child) {
      write_row(*section.rows[next_row++], s, indent, out);
      continue;
    }
    const Section& c = section.children[next_child++];
    const std::string child_path = path.empty() ? c.name : path + "." + c.name;
    out += "\n";
    if (const std::string doc = section_doc(child_path); !doc.empty()) {
      out += comment(indent, doc);
    }
    out += indent + c.name + ":\n";
    write_section(c, child_path, s, indent + "  ", out);
  }
}

}  // namespace

std::string to_yaml(const Scenario& s) {
  static const Section tree = build_tree();
  std::string out =
      "# skyrelay scenario, fully resolved: every key, after built-in defaults (the paper's\n"
      "# Tables I-II), the scenario file and --set overrides. Loading this file reproduces\n"
      "# the scenario exactly; values derived on load (GN positions placed from the seed,\n"
      "# the motor picked by `auto`) are shown in comments.\n";
  write_section(tree, "", s, "", out);
  return out;
}

}  // namespace skyrelay::scenarios
