# Fuzz harnesses for the inputs skyrelay reads from users: scenario files, sweep files, run
# logs, a sweep folder's journals and progress files, and the arrays the Python entry points
# pass (docs/RELIABILITY.md, "Fuzzing"). Each harness defines LLVMFuzzerTestOneInput.
#
# - Always: fuzz_replay_NAME, the harness with replay_main.cpp, which feeds it every file of
#   the committed seed corpus and the regression inputs; a ctest each (fuzz_replay_NAME).
# - With SKYRELAY_FUZZ (the fuzz preset, clang): fuzz_NAME, the harness linked with libFuzzer;
#   scripts/fuzz NAME SECONDS runs it.

set(_skyrelay_fuzz_harnesses
  scenario skyrelay::scenarios
  sweep skyrelay::cosim
  log skyrelay::cosim
  sweep_dir skyrelay::cosim
  plan_arrays skyrelay::cosim)

while(_skyrelay_fuzz_harnesses)
  list(POP_FRONT _skyrelay_fuzz_harnesses name lib)

  add_executable(fuzz_replay_${name} ${name}_fuzz.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_${name} PRIVATE ${lib} nlohmann_json::nlohmann_json
    skyrelay::warnings)
  # sweep_dir checksums journal lines as the journal does (cosim's private sweep_journal.hpp).
  target_include_directories(fuzz_replay_${name} PRIVATE ${PROJECT_SOURCE_DIR}/cosim/src)

  if(BUILD_TESTING)
    set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    # Regression inputs exist once a crash was found; a folder added later needs a re-configure.
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND dirs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_replay_${name} COMMAND fuzz_replay_${name} ${dirs})
    set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 60 LABELS fuzz
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  endif()

  if(SKYRELAY_FUZZ)
    add_executable(fuzz_${name} ${name}_fuzz.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${lib} nlohmann_json::nlohmann_json
      skyrelay::warnings)
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/cosim/src)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endwhile()
