#pragma once
// Drives the skyrelay binary as a user would (tests only).

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "../common/temp_dir.hpp"

namespace skyrelay::testing {

struct Result {
  int code = -1;
  std::string out;  // stdout and stderr together
};

/// Runs a shell command line, stdout and stderr together.
inline Result shell(const std::string& command) {
  Result r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), p)) r.out += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// skyrelay with `args` (shell words).
inline Result sh(const std::string& args) {
  return shell(std::string(SKYRELAY_BIN) + " " + args);
}

/// `p` single-quoted for the shell.
inline std::string quote(const std::filesystem::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

}  // namespace skyrelay::testing
