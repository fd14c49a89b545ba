// Fuzzes the arrays the Python entry points pass to C++: the input's bytes are a slot count,
// that many waypoints (3 doubles each, m) and served GNs (int32 each), given to
// cosim::plan_from_arrays (what skyrelay._core.plan_from_arrays calls) and, slot by slot,
// to cosim::FlightSession::fly_slot (what Session.fly_slot and RelayEnv.step call). A bug is
// anything but a plan, std::invalid_argument or (from fly_plan) the plan check's
// scenarios::ScenarioError: another exception, a crash, a hang or a sanitizer report. A plan
// that is accepted and short is flown: a flight that drew more than the battery must not end
// `completed` (energy is accounted alike on every engine).

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "skyrelay/cosim/run.hpp"
#include "skyrelay/cosim/session.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace {

namespace cosim = skyrelay::cosim;
namespace scenarios = skyrelay::scenarios;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "plan_arrays_fuzz: %s\n%s\n", what, detail.c_str());
  std::abort();
}

// Kinematic playback, three GNs, a small battery (a few minutes of hover), coarse steps:
// flights of a few slots take microseconds, and a long one can run the battery out.
const scenarios::Scenario& scenario() {
  static const scenarios::Scenario s = scenarios::load_default_scenario(
      {"planner.algorithm=hover", "physics.engine=kinematic", "ground_nodes.count=3",
       "uav.battery_wh=2", "physics.step_s=0.1", "physics.log_rate_hz=10", "render.enabled=false"});
  return s;
}

template <class T>
T take(const std::uint8_t*& p, const std::uint8_t* end) {
  T v{};
  if (end - p >= static_cast<std::ptrdiff_t>(sizeof(T))) {
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
  }
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::uint8_t* p = data;
  const std::uint8_t* end = data + size;
  // The count as the caller states it (it may disagree with the arrays, as a Python caller's
  // shapes may); the arrays hold what the bytes hold.
  const std::uint32_t claimed = take<std::uint32_t>(p, end);
  const std::size_t avail = static_cast<std::size_t>(end - p) / (3 * sizeof(double) + 4);
  const std::size_t n = std::min<std::size_t>(avail, 4096);
  std::vector<double> position_m(3 * n);
  std::vector<std::int32_t> served_gn(n);
  for (double& x : position_m) x = take<double>(p, end);
  for (std::int32_t& k : served_gn) k = take<std::int32_t>(p, end);
  // A mismatched shape: the claimed count's low bit drops the last GN.
  if ((claimed & 1u) != 0 && !served_gn.empty()) served_gn.pop_back();

  const scenarios::Scenario& s = scenario();
  try {
    const skyrelay::planner::Plan plan = cosim::plan_from_arrays(s, position_m, served_gn);
    if (plan.position_m.size() != served_gn.size()) fail("plan size differs", "");
    if (plan.position_m.size() <= 64) {
      const cosim::RunRecord r = cosim::fly_plan(s, plan);
      if (r.flown_energy_j > r.battery_j * (1.0 + 1e-9) &&
          r.outcome == skyrelay::physics::FlightOutcome::completed) {
        fail("a flight that drew more than the battery completed",
             std::to_string(r.flown_energy_j) + " J of " + std::to_string(r.battery_j));
      }
    }
  } catch (const std::invalid_argument&) {
  } catch (const scenarios::ScenarioError&) {
    // fly_plan's check: a plan outside the vehicle's limits is bad input, refused before it flies.
  } catch (const std::exception& e) {
    fail("plan_from_arrays or fly_plan threw something other than bad input:", e.what());
  }

  try {
    cosim::FlightSession session(s);
    for (std::size_t i = 0; i < std::min<std::size_t>(served_gn.size(), 16); ++i) {
      const Eigen::Vector3d q(position_m[3 * i], position_m[3 * i + 1], position_m[3 * i + 2]);
      try {
        if (!session.fly_slot(q, served_gn[i])) break;
      } catch (const std::invalid_argument&) {
      }
    }
    const cosim::RunRecord r = session.finish();
    if (r.flown_energy_j > r.battery_j * (1.0 + 1e-9) &&
        r.outcome == skyrelay::physics::FlightOutcome::completed) {
      fail("a session that drew more than the battery completed", std::to_string(r.flown_energy_j));
    }
  } catch (const std::exception& e) {
    fail("a session threw something other than invalid_argument:", e.what());
  }
  return 0;
}
