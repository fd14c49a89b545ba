# pytest on tests/python against the built module (PYTHONPATH) and CLI (SKYRELAY_BIN). No
# bytecode or pytest cache is written into the source tree.
set(_skyrelay_py_env
  "PYTHONPATH=${SKYRELAY_PYTHON_DIR}"
  "SKYRELAY_BIN=$<TARGET_FILE:skyrelay>"
  "PYTHONDONTWRITEBYTECODE=1")
set(_skyrelay_pytest ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
  --rootdir=${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME python_pytest COMMAND ${_skyrelay_pytest} 
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python_pytest PROPERTIES ENVIRONMENT "${_skyrelay_py_env}" TIMEOUT 600)
