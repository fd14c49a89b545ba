#pragma once
// JSON text with no NaN or Inf in it: JSON has no such numbers (a library writes them as
// null without a word), so every --json output is checked where it is written. Generic over
// the JSON type (nlohmann::json and ordered_json), so this header needs no JSON library.

#include <cmath>
#include <stdexcept>
#include <string>

namespace skyrelay {

/// A number that may be unknown (an ETA before the first result): the number, or null.
template <class Json>
Json number_or_null(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

namespace detail {
template <class Json>
void require_finite(const Json& j, const std::string& where) {
  if (j.is_number_float()) {
    if (!std::isfinite(j.template get<double>())) {
      throw std::domain_error("JSON output: " + (where.empty() ? std::string("value") : where) +
                              " is not a finite number");
    }
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      require_finite(it.value(), where.empty() ? it.key() : where + "." + it.key());
    }
  } else if (j.is_array()) {
    std::size_t i = 0;
    for (const auto& v : j) {
      std::string item = where;  // appended: GCC 12 warns falsely (-Wrestrict) on "[" + ...
      item += '[';
      item += std::to_string(i++);
      item += ']';
      require_finite(v, item);
    }
  }
}
}  // namespace detail

/// j.dump(indent), after checking that no number in it is NaN or Inf (std::domain_error
/// naming the key: a bug upstream, reported as a failure, never written as null). Invalid
/// UTF-8 in strings is replaced, not thrown.
template <class Json>
std::string json_text(const Json& j, int indent = -1) {
  detail::require_finite(j, "");
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

}  // namespace skyrelay
