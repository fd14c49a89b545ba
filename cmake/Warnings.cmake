# Warnings live in an interface target that every skyrelay target links PRIVATE,
# so they apply to our code and never leak to consumers or third-party headers.
add_library(skyrelay_warnings INTERFACE)
add_library(skyrelay::warnings ALIAS skyrelay_warnings)
target_compile_options(skyrelay_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wshadow -Wpedantic -Wnon-virtual-dtor -Wconversion-null>)

# Sanitizers, switched on by the asan preset.
option(SKYRELAY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SKYRELAY_SANITIZE)
  target_compile_options(skyrelay_warnings INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(skyrelay_warnings INTERFACE -fsanitize=address,undefined)
endif()

# libFuzzer harnesses (fuzz/), switched on by the fuzz preset; clang only. Every skyrelay
# library is built with the sanitizers and libFuzzer's coverage instrumentation
# (fuzzer-no-link); only the fuzz executables link libFuzzer itself (fuzz/CMakeLists.txt).
option(SKYRELAY_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang)" OFF)
if(SKYRELAY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SKYRELAY_FUZZ needs clang (libFuzzer); use the fuzz preset")
  endif()
  if(SKYRELAY_SANITIZE)
    message(FATAL_ERROR "SKYRELAY_FUZZ sets its own sanitizers; leave SKYRELAY_SANITIZE off")
  endif()
  target_compile_options(skyrelay_warnings INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(skyrelay_warnings INTERFACE -fsanitize=address,undefined)
endif()
