cmake_minimum_required(VERSION 3.25)
project(skyrelay VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SKYRELAY_BUILD_TESTS "Build the unit tests" ON)
option(SKYRELAY_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SKYRELAY_BUILD_PYTHON "Build the Python module (skyrelay._core, pybind11)" ON)
# The Python extension links the static libraries into a shared object, so they are built as
# position-independent code.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(cmake/Warnings.cmake)
include(cmake/Dependencies.cmake)
include(CTest)

# One library per folder; the direction of dependency is
# common <- radio <- planner <- scenarios <- cosim <- app, with physics and render's scene
# types used by scenarios and cosim, and render's GL drawing only by app
# (see docs/ARCHITECTURE.md).
add_subdirectory(common)
add_subdirectory(radio)
add_subdirectory(planner)
add_subdirectory(physics)
add_subdirectory(render)
add_subdirectory(scenarios)
add_subdirectory(cosim)
add_subdirectory(app)
add_subdirectory(python)

if(SKYRELAY_BUILD_TESTS AND BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(SKYRELAY_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# Fuzz harnesses: corpus-replay tests always; libFuzzer programs with SKYRELAY_FUZZ.
add_subdirectory(fuzz)
