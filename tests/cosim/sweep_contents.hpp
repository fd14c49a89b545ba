#pragma once
// The results a sweep.h5 holds, for comparing two sweeps bit for bit (tests only).

#include <filesystem>
#include <map>
#include <string>

#include "skyrelay/cosim/h5.hpp"

namespace skyrelay::cosim::testing {

/// Every dataset under /grid, /instances and /stats (wall times excepted: they are the
/// only thing that legitimately differs between runs), as raw bytes, plus root attributes.
inline std::map<std::string, std::string> contents(const std::filesystem::path& file) {
  H5Reader r(file);
  std::map<std::string, std::string> out;
  for (const std::string group : {"/grid", "/instances", "/stats"}) {
    if (!r.exists(group)) continue;
    for (const auto& name : r.list(group)) {
      const std::string p = group + "/" + name;
      if (name.find("wall_time") != std::string::npos) continue;
      std::string bytes;
      if (name == "seed") {
        const auto v = r.read_uint64(p);
        bytes.assign(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
      } else {
        try {
          const auto v = r.read_double(p);
          bytes.assign(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
        } catch (const H5Error&) {
          for (const auto& s : r.read_strings(p)) bytes += s + '\0';
        }
      }
      out[p] = bytes;
    }
  }
  for (const char* a : {"done", "complete", "instances", "grid_points", "monte_carlo", "fly"}) {
    out[std::string("@") + a] = std::to_string(r.attr_int("/", a));
  }
  for (const char* a :
       {"sweep_hash", "sweep_name", "sweep_source", "sweep_file", "resolved", "base_scenario",
        "seed", "interval", "statistics", "axes", "skyrelay_version"}) {
    out[std::string("@") + a] = r.attr_string("/", a);
  }
  return out;
}

}  // namespace skyrelay::cosim::testing
