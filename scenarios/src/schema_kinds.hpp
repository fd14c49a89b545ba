#pragma once
// The building blocks of the scenario schema: one Row per YAML key, made by a factory
// per kind of value (number, integer, choice, point, ...). A row knows how to read its
// value from YAML, write it back, and check it; the loader and to_yaml only iterate
// rows, so a new key is one row in schema.hpp and a new kind of value one factory here.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "skyrelay/scenarios/scenario.hpp"
#include "text.hpp"

namespace skyrelay::scenarios::detail {

/// Thrown by a row's reader. The loader prefixes the source, line and key.
struct ValueError {
  std::string suffix;   ///< appended to the key, e.g. "[3]" for a list item
  std::string message;  ///< "expected ..., got ..."
  int line = 0;         ///< 1-based line of the offending node; 0 = the key's line
};

/// A failed check of one row's value.
struct Finding {
  std::string suffix;
  std::string message;
};

/// Lines (1-based) of list items a reader saw, by key suffix, so a later check of
/// item 3 can point at item 3's line rather than the list's.
using ItemLines = std::map<std::string, int>;

/// How to_yaml writes a key. A derived value (GN positions placed from the seed, the
/// motor picked by `auto`) is written so that reloading re-derives it; the derived
/// result goes into `note`/`commented` so the reader still sees it.
struct Written {
  std::string value;               ///< YAML flow text
  std::vector<std::string> items;  ///< if non-empty: a block list, one flow item per line
  std::string note;                ///< appended to the doc comment
  bool commented = false;          ///< write the key as a comment (not read back)
};

inline Written written(std::string value) {
  Written w;
  w.value = std::move(value);
  return w;
}

struct Row {
  std::string key;   ///< dotted path, e.g. "uav.mass_kg"; equal to the Scenario field path
  std::string type;  ///< what a valid value looks like, for errors and docs
  std::string doc;   ///< symbol, meaning, unit, and where in the paper it comes from
  std::function<void(const YAML::Node&, Scenario&, ItemLines&)> read;  ///< throws ValueError
  std::function<Written(const Scenario&)> write;
  std::function<std::vector<Finding>(const Scenario&)> check;
};

/// "expected <what>" and the predicate behind it.
template <class T>
struct Bound {
  std::string expected;
  std::function<bool(T)> ok;
};

// Every number has a physically meaningful range, closed or open at zero, so that no input
// can drive a derived quantity to overflow or NaN; messages state the range.

/// [lo, hi].
inline Bound<double> in_range(double lo, double hi) {
  return {"a number in [" + format_double(lo) + ", " + format_double(hi) + "]",
          [lo, hi](double v) { return v >= lo && v <= hi; }};
}
/// (lo, hi]: a physically meaningful range open at zero, e.g. a battery.
inline Bound<double> above_up_to(double lo, double hi) {
  return {"a number in (" + format_double(lo) + ", " + format_double(hi) + "]",
          [lo, hi](double v) { return v > lo && v <= hi; }};
}
inline Bound<std::int64_t> integer_in(std::int64_t lo, std::int64_t hi) {
  return {"an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
          [lo, hi](std::int64_t v) { return v >= lo && v <= hi; }};
}

/// How a node looks in an error message ("got ...").
inline std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      // A quoted scalar has the non-specific tag "!": it is a string even if it looks numeric.
      return node.Tag() == "!" ? "the string \"" + node.Scalar() + "\"" : node.Scalar();
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + (node.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a map";
  }
  return "?";
}

/// 1-based line of a node; 0 for a null node, whose mark yaml-cpp sets past the key.
inline int line_of(const YAML::Node& node) {
  return node.IsNull() || !node.IsDefined() ? 0 : node.Mark().line + 1;
}

/// A plain (unquoted) scalar's text, or ValueError naming `expected`.
inline const std::string& plain_scalar(const YAML::Node& node, const std::string& expected) {
  if (!node.IsScalar() || node.Tag() == "!") {
    throw ValueError{"", "expected " + expected + ", got " + describe(node)};
  }
  return node.Scalar();
}

inline double read_finite(const YAML::Node& node, const std::string& expected,
                          const std::string& suffix = "") {
  try {
    const auto v = parse_double(plain_scalar(node, expected));
    if (!v || !std::isfinite(*v)) {
      throw ValueError{"", "expected " + expected + ", got " + describe(node)};
    }
    return *v;
  } catch (ValueError& e) {
    e.suffix = suffix;
    e.line = line_of(node);
    throw;
  }
}

/// A list of exactly N finite numbers, e.g. [x, y].
template <int N>
Eigen::Matrix<double, N, 1> read_point(const YAML::Node& node, const std::string& expected,
                                       const std::string& suffix = "") {
  if (!node.IsSequence() || node.size() != static_cast<std::size_t>(N)) {
    throw ValueError{suffix, "expected " + expected + ", got " + describe(node), line_of(node)};
  }
  Eigen::Matrix<double, N, 1> p;
  for (int i = 0; i < N; ++i)
    p[i] = read_finite(node[static_cast<std::size_t>(i)], expected, suffix);
  return p;
}

template <class Vec>
std::string point_text(const Vec& p) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < p.size(); ++i) out += (i > 0 ? ", " : "") + format_double(p[i]);
  return out + "]";
}

// A row's key and its accessor from one token sequence, so the YAML key cannot drift
// from the Scenario field it fills: SKYRELAY_FIELD(uav.mass_kg) -> "uav.mass_kg", s.uav.mass_kg.
#define SKYRELAY_FIELD(path)    \
#path, [](auto& s) -> auto& { \
    return s.path;              \
  }

/// A finite double.
template <class Get>
Row real(std::string key, Get get, Bound<double> bound, std::string doc) {
  Row r{std::move(key), bound.expected, std::move(doc), {}, {}, {}};
  r.read = [get, expected = bound.expected](const YAML::Node& n, Scenario& s, ItemLines&) {
    get(s) = read_finite(n, expected);
  };
  r.write = [get](const Scenario& s) { return written(format_double(get(s))); };
  r.check = [get, bound](const Scenario& s) {
    std::vector<Finding> out;
    if (!bound.ok(get(s))) {
      out.push_back({"", "expected " + bound.expected + ", got " + format_double(get(s))});
    }
    return out;
  };
  return r;
}

/// An int field; non-integers ("12.5", "1e3") are type errors.
template <class Get>
Row integer(std::string key, Get get, Bound<std::int64_t> bound, std::string doc) {
  Row r{std::move(key), bound.expected, std::move(doc), {}, {}, {}};
  r.read = [get, expected = bound.expected](const YAML::Node& n, Scenario& s, ItemLines&) {
    const auto v = parse_int64(plain_scalar(n, expected));
    if (!v || *v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
      throw ValueError{"", "expected " + expected + ", got " + describe(n)};
    }
    get(s) = static_cast<int>(*v);
  };
  r.write = [get](const Scenario& s) { return written(std::to_string(get(s))); };
  r.check = [get, bound](const Scenario& s) {
    std::vector<Finding> out;
    if (!bound.ok(get(s))) {
      out.push_back({"", "expected " + bound.expected + ", got " + std::to_string(get(s))});
    }
    return out;
  };
  return r;
}

/// A std::uint64_t field (seeds): every value is valid.
template <class Get>
Row unsigned64(std::string key, Get get, std::string doc) {
  const std::string expected = "an integer in [0, 2^64 - 1]";
  Row r{std::move(key), expected, std::move(doc), {}, {}, {}};
  r.read = [get, expected](const YAML::Node& n, Scenario& s, ItemLines&) {
    const auto v = parse_uint64(plain_scalar(n, expected));
    if (!v) throw ValueError{"", "expected " + expected + ", got " + describe(n)};
    get(s) = *v;
  };
  r.write = [get](const Scenario& s) { return written(std::to_string(get(s))); };
  r.check = [](const Scenario&) { return std::vector<Finding>{}; };
  return r;
}

/// One of a fixed set of names, stored as T (an enum, or the name itself).
template <class T, class Get>
Row choice(std::string key, Get get, std::vector<std::pair<std::string, T>> options,
           std::string doc) {
  std::vector<std::string> names;
  for (const auto& o : options) names.push_back(o.first);
  const std::string expected = "one of " + join(names, "|");
  Row r{std::move(key), expected, std::move(doc), {}, {}, {}};
  r.read = [get, options, names, expected](const YAML::Node& n, Scenario& s, ItemLines&) {
    if (!n.IsScalar()) throw ValueError{"", "expected " + expected + ", got " + describe(n)};
    for (const auto& [name, value] : options) {
      if (n.Scalar() == name) {
        get(s) = value;
        return;
      }
    }
    std::string message = "expected " + expected + ", got " + describe(n);
    if (auto near = nearest(n.Scalar(), names)) message += "; did you mean `" + *near + "`?";
    throw ValueError{"", message};
  };
  r.write = [get, options](const Scenario& s) {
    for (const auto& [name, value] : options) {
      if (get(s) == value) return written(name);
    }
    return written("?");  // unreachable for a scenario the loader built; check() reports it
  };
  r.check = [get, options, expected](const Scenario& s) {
    std::vector<Finding> out;
    bool known = false;
    for (const auto& o : options) known = known || get(s) == o.second;
    if (!known) out.push_back({"", "expected " + expected});
    return out;
  };
  return r;
}

/// choice() for a std::string field whose names are its values.
template <class Get>
Row choice(std::string key, Get get, const std::vector<std::string>& names, std::string doc) {
  std::vector<std::pair<std::string, std::string>> options;
  for (const auto& n : names) options.emplace_back(n, n);
  return choice<std::string>(std::move(key), get, std::move(options), std::move(doc));
}

/// A bool field: YAML true/false.
template <class Get>
Row boolean(std::string key, Get get, std::string doc) {
  return choice<bool>(std::move(key), get, {{"true", true}, {"false", false}}, std::move(doc));
}

/// A fixed-size point [x, y, ...] of numbers, each within `bound`; relations (a GN inside the
/// area, a non-zero direction) live in cross checks.
template <int N, class Get>
Row point(std::string key, Get get, Bound<double> bound, std::string doc) {
  // "a number in [lo, hi]" -> "[x, y, z] (3 numbers in [lo, hi])"
  const std::string expected = (N == 2 ? "[x, y] (2 numbers" : "[x, y, z] (3 numbers") +
                               bound.expected.substr(std::string("a number").size()) + ")";
  Row r{std::move(key), expected, std::move(doc), {}, {}, {}};
  r.read = [get, expected](const YAML::Node& n, Scenario& s, ItemLines&) {
    get(s) = read_point<N>(n, expected);
  };
  r.write = [get](const Scenario& s) { return written(point_text(get(s))); };
  r.check = [get, bound, expected](const Scenario& s) {
    std::vector<Finding> out;
    const auto& p = get(s);
    for (Eigen::Index i = 0; i < p.size(); ++i) {
      if (!bound.ok(p[i])) {
        out.push_back({"", "expected " + expected + ", got " + point_text(p)});
        break;
      }
    }
    return out;
  };
  return r;
}

}  // namespace skyrelay::scenarios::detail
