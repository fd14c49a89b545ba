#pragma once
// Temp files and folders are named with the pid of the process writing them, so that the next
// writer into a folder can tell those of a killed process (gone) from those of a live one.

#include <signal.h>

#include <cerrno>
#include <cstdlib>
#include <optional>
#include <string>

namespace skyrelay {

/// The pid that `name` carries after `prefix` ("<prefix><pid><sep>..."), or nullopt.
inline std::optional<long> pid_after_prefix(const std::string& name, const std::string& prefix,
                                            char sep) {
  if (name.rfind(prefix, 0) != 0) return std::nullopt;
  const std::string rest = name.substr(prefix.size());
  const auto end = rest.find(sep);
  if (end == 0 || end == std::string::npos ||
      rest.substr(0, end).find_first_not_of("0123456789") != std::string::npos) {
    return std::nullopt;
  }
  const long pid = std::strtol(rest.substr(0, end).c_str(), nullptr, 10);
  return pid > 0 ? std::optional<long>(pid) : std::nullopt;
}

/// True if no process `pid` exists (kill(pid, 0) fails with ESRCH); false if it is alive or
/// cannot be told (another user's process), so nothing of a live writer is ever removed.
inline bool process_gone(long pid) {
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace skyrelay
