#pragma once
// Attributes of a run log read by their layout entry; a missing one is an H5Error naming it
// (object@name), so no reader makes up a value. Private to cosim (log.cpp, replay.cpp).

#include <cmath>
#include <cstdint>
#include <string>

#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/log_layout.hpp"

namespace skyrelay::cosim::detail {

/// Runs `read` of `file`; an H5Error that does not name the file yet gets it in front, so
/// every reader's message says which file (the layout lookups name only the entry).
template <typename F>
auto naming_file(const std::string& file, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const H5Error& e) {
    const std::string what = e.what();
    if (what.rfind(file, 0) == 0) throw;
    throw H5Error(file + ": " + what);
  }
}

inline void require_attr(const H5Reader& rd, const run_log::Entry& e) {
  if (!rd.has_attr(e.path(), std::string(e.name))) throw H5Error(e.where() + ": missing");
}
inline std::string attr_string(const H5Reader& rd, const run_log::Entry& e) {
  require_attr(rd, e);
  return rd.attr_string(e.path(), std::string(e.name));
}
/// Finite, as every writer of a log makes it: a NaN or Inf is a damaged or forged log.
inline double attr_double(const H5Reader& rd, const run_log::Entry& e) {
  require_attr(rd, e);
  const double v = rd.attr_double(e.path(), std::string(e.name));
  if (!std::isfinite(v)) {
    throw H5Error(e.where() + ": expected a finite number, got " + std::to_string(v));
  }
  return v;
}
inline std::int64_t attr_int(const H5Reader& rd, const run_log::Entry& e) {
  require_attr(rd, e);
  return rd.attr_int(e.path(), std::string(e.name));
}

}  // namespace skyrelay::cosim::detail
