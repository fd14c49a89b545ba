#pragma once
// The one name table of each choice: an array of (name, value) pairs per enum, used by the
// scenario loader, logs, summaries and command lines alike, so a name cannot be spelt two ways
// and no unknown name falls back silently to a default.

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace skyrelay {

template <class E, std::size_t N>
using NameTable = std::array<std::pair<std::string_view, E>, N>;

/// Name of a choice from its table; throws std::invalid_argument for a value not in it (a
/// table missing one of its enum's values is a programming error).
template <class E, std::size_t N>
constexpr std::string_view name_of(const NameTable<E, N>& table, E value) {
  for (const auto& [name, v] : table) {
    if (v == value) return name;
  }
  throw std::invalid_argument("value missing from its name table");
}

/// The choice named `name` in its table, or nullopt.
template <class E, std::size_t N>
constexpr std::optional<E> value_of(const NameTable<E, N>& table, std::string_view name) {
  for (const auto& [n, v] : table) {
    if (n == name) return v;
  }
  return std::nullopt;
}

/// "a|b|c": the names, for messages and help texts.
template <class E, std::size_t N>
std::string names_joined(const NameTable<E, N>& table, std::string_view separator = "|") {
  std::string out;
  for (const auto& [n, v] : table) {
    if (!out.empty()) out += separator;
    out += n;
  }
  return out;
}

}  // namespace skyrelay
