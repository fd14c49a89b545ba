#include "text.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <numeric>

namespace skyrelay::scenarios::detail {

std::string format_double(double v) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, result.ptr);
}

namespace {

std::string_view strip_plus(std::string_view text) {
  // "+-1" must stay invalid, so only one '+' directly before a digit or '.' is dropped.
  if (text.size() > 1 && text.front() == '+' && text[1] != '-' && text[1] != '+') {
    text.remove_prefix(1);
  }
  return text;
}

template <class T>
std::optional<T> parse_whole(std::string_view text) {
  text = strip_plus(text);
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
  return value;
}

}  // namespace

std::optional<double> parse_double(std::string_view text) {
  return parse_whole<double>(text);
}
std::optional<std::int64_t> parse_int64(std::string_view text) {
  return parse_whole<std::int64_t>(text);
}
std::optional<std::uint64_t> parse_uint64(std::string_view text) {
  return parse_whole<std::uint64_t>(text);
}

std::size_t edit_distance(std::string_view a, std::string_view b, std::size_t cap) {
  // The length difference is a lower bound.
  if ((a.size() > b.size() ? a.size() - b.size() : b.size() - a.size()) > cap) return cap + 1;
  if (cap < std::max(a.size(), b.size())) {
    // So is the bag distance: an edit changes the count of at most one character a has in
    // excess of b, and of one that b has in excess of a. Cheap, and it rejects most names.
    std::array<std::ptrdiff_t, 256> excess{};  // count in a minus count in b
    for (const char c : a) ++excess[static_cast<unsigned char>(c)];
    for (const char c : b) --excess[static_cast<unsigned char>(c)];
    std::size_t only_a = 0, only_b = 0;
    for (const char c : a) {
      std::ptrdiff_t& e = excess[static_cast<unsigned char>(c)];
      if (e > 0) {
        only_a += static_cast<std::size_t>(e);
        e = 0;  // counted once per character
      }
    }
    for (const char c : b) {
      std::ptrdiff_t& e = excess[static_cast<unsigned char>(c)];
      if (e < 0) {
        only_b += static_cast<std::size_t>(-e);
        e = 0;
      }
    }
    if (std::max(only_a, only_b) > cap) return cap + 1;
  }
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    std::size_t row_min = row[0];
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
      row_min = std::min(row_min, row[j]);
    }
    // No later row goes below the smallest entry of this one.
    if (row_min > cap) return cap + 1;
  }
  return row[b.size()];
}

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

std::optional<std::string> nearest(std::string_view word,
                                   const std::vector<std::string>& candidates) {
  const std::string w = lower(word);
  std::optional<std::string> best;
  std::size_t best_distance = 0;
  for (const auto& c : candidates) {
    const std::string lc = lower(c);
    std::size_t d = edit_distance(w, lc);
    // A truncated name ("AT4130" for "AT4130_KV230") is as good as a one-letter typo.
    if (w.size() >= 3 && lc.starts_with(w)) d = std::min<std::size_t>(d, 1);
    if (!best || d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  // A third of the word's length, at least 2: catches typos and unit mix-ups
  // (kwh vs wh) without suggesting unrelated keys.
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  if (!best || best_distance > limit) return std::nullopt;
  return best;
}

std::string join(const std::vector<std::string>& items, std::string_view separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

}  // namespace skyrelay::scenarios::detail
