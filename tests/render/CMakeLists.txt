# Frame geometry, screen tiles and label placement on the CPU: no GL needed, always built.
skyrelay_add_test(test_render_geometry
  SOURCES geometry_test.cpp labels_test.cpp
  LIBS skyrelay::render_scene)

# Renderer tests: only with the OSMesa renderer. Frames are small (320x180) so the suite is
# fast and also runs under the asan preset.
if(TARGET skyrelay::render_gl)
  skyrelay_add_test(test_render
    SOURCES render_test.cpp replay_test.cpp
    LIBS skyrelay::render_gl skyrelay::cosim skyrelay::scenarios)
  target_compile_definitions(test_render PRIVATE SKYRELAY_BIN="$<TARGET_FILE:skyrelay>")
  add_dependencies(test_render skyrelay)
  # llvmpipe (LLVM's JIT) keeps a few allocations until exit; LeakSanitizer would report
  # them. The suppressions name only Mesa's and LLVM's own libraries.
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
    ${CMAKE_CURRENT_BINARY_DIR}/lsan_env.cmake)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/lsan_env.cmake
    "set_tests_properties(\${test_render_TESTS} PROPERTIES ENVIRONMENT \"SKYRELAY_SOURCE_DIR=${PROJECT_SOURCE_DIR};LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp\")\n")
endif()
