// Monte Carlo sweeps: the sweep file checked whole, then run on worker threads into sweep.h5
// (the Python layer reads sweep.h5 back).

#include <pybind11/stl.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>

#include "core.hpp"
#include "skyrelay/cosim/sweep.hpp"

namespace skyrelay::python {

void register_sweeps(py::module_& m) {
  py::class_<cosim::SweepSpec>(m, "SweepSpec", "A validated sweep (cosim::SweepSpec).")
      .def_static(
          "load_file",
          [](const std::string& path, const std::vector<std::string>& sets) {
            return cosim::load_sweep_file(path, sets);
          },
          py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
          "Reads and validates a sweep file (as `skyrelay sweep FILE --set ...`).")
      .def_static(
          "parse",
          [](const std::string& text, const std::string& source,
             const std::vector<std::string>& sets) {
            return cosim::parse_sweep(text, source, sets);
          },
          py::arg("text"), py::arg("source"), py::arg("overrides") = std::vector<std::string>{},
          "Validates sweep YAML text; `source` names it in errors and locates a relative base.")
      .def("set_monte_carlo", &cosim::set_monte_carlo, py::arg("monte_carlo"), "Sets M (as --mc).")
      .def_readwrite("fly", &cosim::SweepSpec::fly, "Fly every instance (as --fly).")
      .def_readonly("name", &cosim::SweepSpec::name)
      .def_readonly("monte_carlo", &cosim::SweepSpec::monte_carlo)
      .def_property_readonly("instances", &cosim::SweepSpec::instances)
      .def_property_readonly("grid_points", &cosim::SweepSpec::grid_points)
      .def("warnings", &cosim::sweep_warnings,
           "Valid but probably unintended settings (the CLI prints them as warnings).")
      .def("resolved_yaml", &cosim::SweepSpec::resolved_yaml, "The sweep as run, YAML.");

  m.def(
      "run_sweep",
      [](const cosim::SweepSpec& spec, const std::string& out, int jobs, bool progress) {
        std::atomic<bool> cancel{false};
        cosim::SweepOptions opt;
        opt.jobs = jobs;
        opt.cancel = &cancel;
        // The progress callback runs on this thread every progress_interval_s: where Ctrl-C is
        // polled. A cancelled sweep starts no new instance; those in flight finish and sweep.h5
        // is written, as with the CLI's first Ctrl-C.
        const auto print = progress ? cosim::stderr_progress(::isatty(STDERR_FILENO) == 1)
                                    : std::function<void(const cosim::SweepProgress&)>{};
        const CancelCheck check = python_cancel_check();
        opt.progress = [&](const cosim::SweepProgress& p) {
          if (print) print(p);
          if (check && !cancel.load() && check()) cancel = true;
        };
        // A copy, taken with the GIL: another thread may change the spec (fly,
        // set_monte_carlo) while this one runs without it.
        const cosim::SweepSpec frozen = spec;
        const cosim::SweepOutcome r =
            without_gil([&] { return cosim::run_sweep(frozen, out, opt); });
        if (cancel.load()) {
          if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
          throw py::error_already_set();
        }
        py::dict d;
        d["total"] = r.total;
        d["resumed"] = r.resumed;
        d["run"] = r.run;
        d["failed"] = r.failed;
        d["complete"] = r.complete;
        d["wall_time_s"] = r.wall_time_s;
        d["h5_path"] = r.h5_path.string();
        return d;
      },
      py::arg("spec"), py::arg("out"), py::arg("jobs") = 0, py::arg("progress") = false,
      "Runs (or resumes) a sweep into out/ (cosim::run_sweep, as `skyrelay sweep`) without the "
      "GIL; jobs 0 = every core.");
}

}  // namespace skyrelay::python
