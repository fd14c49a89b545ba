include(GoogleTest)

# skyrelay_add_test(NAME SOURCES a.cpp b.cpp LIBS skyrelay::radio ...)
# One executable per module folder; every TEST becomes its own ctest entry.
function(skyrelay_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main skyrelay::warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "SKYRELAY_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(common)
add_subdirectory(radio)
add_subdirectory(planner)
add_subdirectory(physics)
add_subdirectory(render)
add_subdirectory(scenarios)
add_subdirectory(cosim)
add_subdirectory(app)

# The Python tools (tools/): pytest against the built binary, with Debian's python3 (the one
# install-deps gives h5py, numpy, matplotlib and pytest) ahead of any other on the PATH.
find_program(SKYRELAY_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SKYRELAY_SYSTEM_PYTHON3 python3)
add_test(NAME Tools.pytest
  COMMAND ${SKYRELAY_SYSTEM_PYTHON3} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tools)
set_tests_properties(Tools.pytest PROPERTIES TIMEOUT 300
  ENVIRONMENT "SKYRELAY_SOURCE_DIR=${PROJECT_SOURCE_DIR};SKYRELAY_BIN=$<TARGET_FILE:skyrelay>")

# The Python module's tests and the example notebooks (when the module is built).
if(TARGET skyrelay_python)
  add_subdirectory(python)
  add_subdirectory(examples)
endif()
