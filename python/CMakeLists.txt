# The Python module: the compiled part skyrelay._core (pybind11, python/src/) and the pure-Python
# package python/skyrelay/, assembled in the build tree as <build>/python/skyrelay/ so that
# PYTHONPATH=<build>/python imports it. setup.py builds this target for `pip install`.
if(NOT SKYRELAY_BUILD_PYTHON)
  return()
endif()
if(SKYRELAY_SANITIZE)
  # An ASan-instrumented extension loads into an uninstrumented python3 only with the ASan
  # runtime preloaded, and then reports the interpreter's own allocations as leaks. The
  # sanitizer build checks the C++ (the same code the module calls); the Python tests run in
  # the release build.
  message(STATUS "skyrelay: Python module not built in the sanitizer build")
  return()
endif()

# Debian's numpy, h5py, pytest and Jupyter are installed for the system interpreter; a python3
# earlier in PATH (pyenv, conda) would get a module it cannot use with them. Pass
# -DPython3_EXECUTABLE=... to build for another interpreter (setup.py passes the one running
# pip).
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.10 CONFIG)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "skyrelay: Python module disabled (needs python3-dev and pybind11-dev)")
  return()
endif()
message(STATUS "skyrelay: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

set(SKYRELAY_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "PYTHONPATH of the built module")
# NO_EXTRAS: no link-time optimisation (slow to link, and the static libraries are not LTO
# objects) and no strip.
pybind11_add_module(skyrelay_python MODULE NO_EXTRAS
  src/module.cpp
  src/arrays.cpp
  src/errors.cpp
  src/runs.cpp
  src/sweeps.cpp)
target_link_libraries(skyrelay_python PRIVATE skyrelay::cosim skyrelay::scenarios skyrelay::planner
  skyrelay::common skyrelay::warnings)
set_target_properties(skyrelay_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/skyrelay)

# The pure-Python files are linked, not copied, into the build tree: an edit needs no rebuild.
file(GLOB _skyrelay_py_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/skyrelay
  ${CMAKE_CURRENT_SOURCE_DIR}/skyrelay/*.py ${CMAKE_CURRENT_SOURCE_DIR}/skyrelay/*.pyi
  ${CMAKE_CURRENT_SOURCE_DIR}/skyrelay/py.typed)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/skyrelay)
foreach(_f ${_skyrelay_py_files})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/skyrelay/${_f} ${CMAKE_CURRENT_BINARY_DIR}/skyrelay/${_f}
    SYMBOLIC)
endforeach()
