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
# The Python module's tests and the example notebooks (when the module is built).
if(TARGET skyrelay_python)
  add_subdirectory(python)
  add_subdirectory(examples)
endif()
