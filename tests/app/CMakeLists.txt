skyrelay_add_test(test_app SOURCES cli_test.cpp full_disk_test.cpp sweep_cli_test.cpp malformed_test.cpp LIBS skyrelay::cosim nlohmann_json::nlohmann_json)
target_compile_definitions(test_app PRIVATE SKYRELAY_BIN="$<TARGET_FILE:skyrelay>")
add_dependencies(test_app skyrelay)
# The full-disk test renders: llvmpipe's allocations kept until exit are suppressed as for
# test_render (tests/render/lsan.supp names only Mesa's and LLVM's libraries).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/lsan_env.cmake)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/lsan_env.cmake
  "set_tests_properties(\${test_app_TESTS} PROPERTIES ENVIRONMENT \"SKYRELAY_SOURCE_DIR=${PROJECT_SOURCE_DIR};LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/render/lsan.supp\")\n")

# Against a real local Slurm (scripts/slurm-local, root): one test, run alone.
add_executable(test_slurm slurm_test.cpp)
target_link_libraries(test_slurm PRIVATE skyrelay::cosim nlohmann_json::nlohmann_json GTest::gtest
  GTest::gtest_main skyrelay::warnings)
target_compile_definitions(test_slurm PRIVATE SKYRELAY_BIN="$<TARGET_FILE:skyrelay>")
add_dependencies(test_slurm skyrelay)
gtest_discover_tests(test_slurm DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE TIMEOUT 400
  ENVIRONMENT "SKYRELAY_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
