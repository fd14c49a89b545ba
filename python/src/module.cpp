// skyrelay._core: the C++ libraries for Python. The package python/skyrelay/ builds the
// user-facing API on these functions (docs/PYTHON.md); nothing here re-implements a model.

#include "core.hpp"

PYBIND11_MODULE(_core, m) {
  namespace sp = skyrelay::python;
  m.doc() =
      "Compiled core of skyrelay: scenarios, planning, flights, runs, flight sessions, sweeps "
      "and validation, bound from the C++ libraries. Use the skyrelay package.";
  sp::init_main_thread();
  sp::register_errors(m);
  sp::register_runs(m);
  sp::register_sweeps(m);
}
