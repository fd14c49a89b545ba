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
