#pragma once
// Cooperative cancellation of long computations. A caller that may want to stop planning or a
// flight early (the Python module on Ctrl-C) passes a check; the loops poll it between units of
// work (a slot count N of the planner's search, an outer iteration of Algorithm 1, a second of
// simulated flight) and throw Cancelled when it returns true. An empty check is never called.

#include <functional>
#include <stdexcept>
#include <string_view>

namespace skyrelay {

/// Returns true to stop. Called from the thread that started the work: a computation that
/// uses worker threads (the planner's search over N) polls it there and tells its workers.
using CancelCheck = std::function<bool()>;

/// Thrown by a loop whose CancelCheck returned true. Nothing partial is returned.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

inline void throw_if_cancelled(const CancelCheck& cancel) {
  if (cancel && cancel()) throw Cancelled();
}

/// How far a long computation is, reported where it polls for cancellation: `done` of
/// `total` `unit`s of `stage` (total 0: not known in advance, e.g. a search over N).
struct Progress {
  std::string_view stage;  ///< "planning", "flying"
  double done = 0.0;
  double total = 0.0;
  std::string_view unit;  ///< "s" of simulated flight, "slot counts", "iterations"
};
/// Called from the thread that started the work, never concurrently (workers' reports are
/// forwarded there); an empty report is never called.
using ProgressReport = std::function<void(const Progress&)>;

inline void report_progress(const ProgressReport& report, const Progress& p) {
  if (report) report(p);
}

}  // namespace skyrelay
