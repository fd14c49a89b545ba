
#include <chrono>
#include <memory>
#include <regex>

#include "core.hpp"
#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/sweep.hpp"
#include "skyrelay/planner/plan.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::python {
namespace {

// Exception types live as long as the module (never freed: the interpreter may outlive us).
PyObject* g_error = nullptr;
PyObject* g_scenario_error = nullptr;
PyObject* g_plan_error = nullptr;
PyObject* g_sweep_error = nullptr;
unsigned long g_main_thread = 0;

PyObject* new_type(py::module_& m, const char* name, PyObject* base, const char* doc) {
  const std::string qualified = std::string("skyrelay.") + name;
  PyObject* t = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base, nullptr);
  if (t == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(t));  // the module holds a reference too
  return t;
}

py::object none_if_empty(const std::string& s) {
  return s.empty() ? py::object(py::none()) : py::object(py::str(s));
}

// Raises `type` with message `what` and the location fields (None where unknown).
void raise_with_fields(PyObject* type, const char* what, py::object file, py::object line,
                       py::object key, py::list issues) {
  py::object exc = py::reinterpret_borrow<py::object>(type)(py::str(what));
  exc.attr("file") = std::move(file);
  exc.attr("line") = std::move(line);
  exc.attr("key") = std::move(key);
  exc.attr("issues") = std::move(issues);
  PyErr_SetObject(type, exc.ptr());
}

void raise_scenario_error(const scenarios::ScenarioError& e) {
  py::list issues;
  for (const scenarios::ScenarioIssue& i : e.issues()) {
    py::dict d;
    d["file"] = i.source;
    d["line"] = i.line > 0 ? py::object(py::int_(i.line)) : py::object(py::none());
    d["key"] = none_if_empty(i.key);
    d["message"] = i.message;
    d["text"] = scenarios::format_issue(i);
    issues.append(std::move(d));
  }
  if (!e.issues().empty()) {
    const py::dict first = issues[0];
    raise_with_fields(g_scenario_error, e.what(), first["file"], first["line"], first["key"],
                      issues);
    return;
  }
  // Raised outside the loader (a check of the run): only "key: message" text.
  static const std::regex key_first(R"(^([A-Za-z_][A-Za-z0-9_.\[\]]*): )");
  std::cmatch m;
  const bool has_key = std::regex_search(e.what(), m, key_first);
  raise_with_fields(g_scenario_error, e.what(), py::none(), py::none(),
                    has_key ? py::object(py::str(m[1].str())) : py::object(py::none()), issues);
}

// Sweep errors list problems as "file:line: key: message" lines (a grid key after its section,
// "grid: payload.antennas: ..."); the first line gives the fields, the key is the innermost.
void raise_sweep_error(const cosim::SweepError& e) {
  static const std::regex located(R"(^([^\n]*?):([0-9]+): )");
  static const std::regex key_prefix(R"(^([A-Za-z_][A-Za-z0-9_.\[\]]*): )");
  std::cmatch m;
  if (!std::regex_search(e.what(), m, located)) {
    raise_with_fields(g_sweep_error, e.what(), py::none(), py::none(), py::none(), py::list());
    return;
  }
  const char* rest = e.what() + m.length(0);
  std::string key;
  for (std::cmatch k; std::regex_search(rest, k, key_prefix); rest += k.length(0)) key = k[1].str();
  raise_with_fields(g_sweep_error, e.what(), py::str(m[1].str()), py::int_(std::stoi(m[2].str())),
                    none_if_empty(key), py::list());
}

}  // namespace

void register_errors(py::module_& m) {
  g_error = new_type(m, "Error", PyExc_Exception,
                     "Base class of the errors skyrelay raises for bad input or failed runs.");
  g_scenario_error = new_type(
      m, "ScenarioError", g_error,
      "Bad scenario input: str(e) is the text `skyrelay` prints after 'skyrelay: error: ', one\n"
      "line per problem ('file:line: key: expected ..., got ...').\n\n"
      "Attributes (of the first problem; None where the message has none):\n"
      "  file   the scenario file, '--set' for an override, '<dict>' for a dict\n"
      "  line   1-based line in file\n"
      "  key    the dotted key, e.g. 'uav.mass_kg'\n"
      "  issues every problem as a dict with file, line, key, message and text");
  g_plan_error = new_type(m, "PlanError", g_error,
                          "The planner cannot meet the request (e.g. a battery too small for one "
                          "slot); str(e) says why.");
  g_sweep_error = new_type(m, "SweepError", g_scenario_error,
                           "Bad sweep file or unusable output folder; file, line and key are "
                           "those of the first problem listed.");
  for (PyObject* t : {g_scenario_error, g_sweep_error}) {
    for (const char* a : {"file", "line", "key"}) PyObject_SetAttrString(t, a, Py_None);
  }
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const scenarios::ScenarioError& e) {
      raise_scenario_error(e);
    } catch (const cosim::SweepError& e) {
      raise_sweep_error(e);
    } catch (const planner::PlanError& e) {
      PyErr_SetString(g_plan_error, e.what());
    } catch (const cosim::H5Error& e) {
      PyErr_SetString(g_error, e.what());
    } catch (const Cancelled&) {
      if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });
}

void init_main_thread() {
  g_main_thread =
      py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
}

CancelCheck python_cancel_check() {
  if (PyThread_get_thread_ident() != g_main_thread) return {};
  using Clock = std::chrono::steady_clock;
  auto last = std::make_shared<Clock::time_point>(Clock::now());
  return [last] {
    const auto now = Clock::now();
    if (now - *last < std::chrono::milliseconds(20)) return false;
    *last = now;
    py::gil_scoped_acquire gil;
    return PyErr_CheckSignals() != 0;  // a handler raised (KeyboardInterrupt): stop
  };
}

}  // namespace skyrelay::python
