# The skyrelay command line: thin; everything it does lives in the libraries.
# One file per group of subcommands, registered in main.cpp.
add_executable(skyrelay main.cpp cmd_core.cpp)
target_link_libraries(skyrelay PRIVATE skyrelay::cosim skyrelay::scenarios CLI11::CLI11 skyrelay::warnings)
