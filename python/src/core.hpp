#pragma once
// Shared pieces of skyrelay._core: numpy views that keep their owner alive, the exception types,
// and running C++ work without the GIL while Ctrl-C still interrupts it.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "skyrelay/common/cancel.hpp"

namespace skyrelay::python {

namespace py = pybind11;

// ---- arrays.cpp: zero-copy, read-only numpy views into C++ vectors owned by `owner`.
py::array view(const std::vector<double>& v, py::handle owner);
py::array view(const std::vector<int>& v, py::handle owner);
py::array view(const std::vector<Eigen::Vector3d>& v, py::handle owner);        // (T, 3)
py::array view(const std::vector<Eigen::Vector4d>& v, py::handle owner);        // (T, 4)
py::array view(const std::vector<std::array<double, 4>>& v, py::handle owner);  // (T, 4)
py::array view(const Eigen::VectorXd& v, py::handle owner);
/// A new array (computed columns such as SNR in dB). Read-only like the views.
py::array owned(std::vector<double> v);
/// An entry's data from cosim::RunLogVisitor, shaped `dims`: a read-only view kept alive by
/// `owner` when the data lives in the record, else a copy.
py::array log_array(std::span<const double> data, const std::vector<std::uint64_t>& dims,
                    bool in_record, py::handle owner);
py::array log_array(std::span<const std::int32_t> data, const std::vector<std::uint64_t>& dims,
                    bool in_record, py::handle owner);
py::array owned(const std::vector<Eigen::Vector3d>& v);  // (T, 3)

// ---- errors.cpp
/// Creates Error, ScenarioError, PlanError and SweepError in `m` and registers the translators
/// of the C++ exceptions.
void register_errors(py::module_& m);

/// A CancelCheck for work started from this thread: polls Python's signal handlers (so that
/// Ctrl-C raises KeyboardInterrupt) at most every 20 ms. Empty off the main thread, where
/// Python runs no signal handlers.
CancelCheck python_cancel_check();
/// Remembers the interpreter's main thread (called at import).
void init_main_thread();

/// Runs f() with the GIL released. A cancellation (Ctrl-C seen by the check) is raised as the
/// Python exception the signal handler set, KeyboardInterrupt by default.
template <class F>
auto without_gil(F&& f) -> decltype(f()) {
  try {
    py::gil_scoped_release release;
    return f();
  } catch (const Cancelled&) {
    if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
}

// ---- runs.cpp: scenarios, plans, flights, runs, sessions, validation.
void register_runs(py::module_& m);
// ---- sweeps.cpp
void register_sweeps(py::module_& m);

}  // namespace skyrelay::python
