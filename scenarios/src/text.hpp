#pragma once
// Small text helpers of the scenario loader: number formatting that round-trips,
// strict number parsing, and edit distances for did-you-mean suggestions.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace skyrelay::scenarios::detail {

/// Shortest text that parses back to exactly `v` (std::to_chars), so to_yaml round-trips.
std::string format_double(double v);

/// Whole-string parses; nullopt if `text` is not entirely a number of that kind.
/// A leading '+' is accepted as YAML allows it.
std::optional<double> parse_double(std::string_view text);
std::optional<std::int64_t> parse_int64(std::string_view text);
std::optional<std::uint64_t> parse_uint64(std::string_view text);

/// Levenshtein distance. With `cap`: exact when it is at most cap, else some value above cap
/// (the computation stops as soon as the distance is known to exceed it).
std::size_t edit_distance(std::string_view a, std::string_view b,
                          std::size_t cap = static_cast<std::size_t>(-1));

/// The candidate nearest to `word`, if it is near enough to be a plausible typo.
std::optional<std::string> nearest(std::string_view word,
                                   const std::vector<std::string>& candidates);

/// "a|b|c".
std::string join(const std::vector<std::string>& items, std::string_view separator);

}  // namespace skyrelay::scenarios::detail
