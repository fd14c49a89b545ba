#pragma once
// The physics data (motor curves, vehicles): YAML files compiled into the binary, or the
// *.yaml files of a folder a caller names explicitly.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace skyrelay::physics::detail {

struct EmbeddedFile {
  const char* name;    ///< file stem, the name scenarios use
  const char* source;  ///< for messages: "physics/motors/X.yaml (embedded)"
  const char* text;
};

/// physics/motors/*.yaml and physics/vehicles/*.yaml at build time, sorted by name.
const std::vector<EmbeddedFile>& embedded_motors();
const std::vector<EmbeddedFile>& embedded_vehicles();

inline std::vector<std::string> names_of(const std::vector<EmbeddedFile>& files) {
  std::vector<std::string> names;
  for (const auto& f : files) names.emplace_back(f.name);
  return names;
}

inline const EmbeddedFile* find_embedded(const std::vector<EmbeddedFile>& files,
                                         const std::string& name) {
  for (const auto& f : files)
    if (name == f.name) return &f;
  return nullptr;
}

/// Stems of the regular *.yaml files in `dir`, sorted (directory order is unspecified).
/// A folder named explicitly must exist: throws std::runtime_error if it cannot be read.
inline std::vector<std::string> yaml_stems(const std::filesystem::path& dir, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw std::runtime_error(dir.string() + ": no such " + what + " folder");
  }
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") {
      names.push_back(entry.path().stem().string());
    }
  }
  if (ec)
    throw std::runtime_error(dir.string() + ": cannot read " + what + " folder: " + ec.message());
  std::sort(names.begin(), names.end());
  return names;
}

/// The text of a file, or std::runtime_error naming it.
inline std::string read_file_text(const std::filesystem::path& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open " + what);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// "unknown <what> 'name'; available: a b c".
inline std::string unknown_name(const char* what, const std::string& name,
                                const std::vector<std::string>& names) {
  std::string msg = std::string("unknown ") + what + " '" + name + "'; available:";
  if (names.empty()) msg += " (none)";
  for (const auto& n : names) msg += " " + n;
  return msg;
}

/// The compiled-in file `name`, parsed by parse(text, source, stem); unknown: an error listing
/// the names there are.
template <typename Parse>
auto parse_embedded(const std::vector<EmbeddedFile>& files, const std::string& name,
                    const char* what, Parse&& parse) {
  const EmbeddedFile* f = find_embedded(files, name);
  if (f == nullptr) throw std::runtime_error(unknown_name(what, name, names_of(files)));
  return parse(std::string(f->text), std::string(f->source), std::string(f->name));
}

/// `<dir>/<name>.yaml` read by load(path) from a folder named explicitly: a missing folder or
/// name is an error listing what the folder holds.
template <typename Load>
auto load_from_folder(const std::filesystem::path& dir, const std::string& name, const char* what,
                      Load&& load) {
  const auto names = yaml_stems(dir, what);
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw std::runtime_error(dir.string() + ": " + unknown_name(what, name, names));
  }
  return load(dir / (name + ".yaml"));
}

}  // namespace skyrelay::physics::detail
